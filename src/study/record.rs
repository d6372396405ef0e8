//! One state of a study as it is reported and checkpointed: the solver's outcome, the
//! scene's observables (for a physical solution only), the error estimate, how it was
//! reached, and what a continuation needs to resume from it.

use super::estimate::ErrorEstimate;
use crate::config::panel::Quantity;
use crate::config::{Axis, DEFAULT_MEMBRANE_THICKNESS};
use crate::physics::{Enveloped, Repulsion, enveloped};
use crate::scene::branches::Mark;
use crate::scene::observe::Observed;
use crate::scene::{
    BranchEnd, BranchKind, Checkpoint, PinnedEnvelope, Role, Scene, Spec, State, Verdict,
};
use crate::sqp::{ActiveKind, ConstraintRef, Status};
use serde::{Deserialize, Serialize};

/// How a state ended: a physical solution, one held by the wrapping limits, a solver
/// failure, or `failed` when no start could be solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordStatus {
    /// Converged, on no wrapping limit: a physical state.
    Converged,
    /// Physical, but the solver stopped by its predicted-decrease test with the scaled KKT
    /// residual above tolerance: the numbers are kept (a minimum to the precision of that
    /// test), flagged as not certified by the KKT conditions.
    Stalled,
    /// The solver converged, but onto a limit the model draws around its physical branch
    /// (a closed neck, fold-back, a slope limit): not a physical answer.
    OnWrappingLimit,
    /// The solver ran out of iterations.
    MaxIterations,
    /// No feasible point was found.
    Infeasible,
    /// The solver broke down numerically.
    NumericalFailure,
    /// The scene produced no state (no start fitted its charts).
    Failed,
}

impl From<Status> for RecordStatus {
    fn from(s: Status) -> Self {
        match s {
            Status::Converged => RecordStatus::Converged,
            Status::MaxIterations => RecordStatus::MaxIterations,
            Status::Infeasible => RecordStatus::Infeasible,
            Status::NumericalFailure => RecordStatus::NumericalFailure,
        }
    }
}

impl std::fmt::Display for RecordStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RecordStatus::Converged => "converged",
            RecordStatus::Stalled => "stalled",
            RecordStatus::OnWrappingLimit => "on_wrapping_limit",
            RecordStatus::MaxIterations => "max_iterations",
            RecordStatus::Infeasible => "infeasible",
            RecordStatus::NumericalFailure => "numerical_failure",
            RecordStatus::Failed => "failed",
        })
    }
}

/// What a physical answer is (model.md, "The end of wrapping").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Necks open, above the membrane thickness.
    Open,
    /// A neck rests on the membrane thickness: a constraint-active optimum.
    TightNeck,
    /// Every particle enclosed by a closed shell (E_env per particle): past the end of the
    /// open-neck branch, or lower than its state.
    Enveloped,
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Phase::Open => "open",
            Phase::TightNeck => "tight_neck",
            Phase::Enveloped => "enveloped",
        })
    }
}

/// An active constraint as reported. A spacing's bound is reported for the spacing L
/// itself (its multiplier is dE/dL), whatever variable holds it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Active {
    /// The constraint's name.
    pub name: String,
    /// The constraint group (for a bound: its role, or the variable) the entry belongs to.
    pub group: String,
    /// Its kind.
    pub kind: ActiveKind,
    /// What the constraint is for, where the scene says.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<Role>,
    /// Its multiplier.
    pub multiplier: f64,
}

impl Active {
    /// The active set of a state, multipliers of spacing bounds per unit L.
    pub fn of<S: Scene>(st: &State<S>) -> Vec<Active> {
        let m = &st.model;
        let groups = m.nlp.constraint_groups();
        st.solution
            .active
            .iter()
            .map(|a| {
                let role = m.roles.of(a);
                let (group, per_unit) = match a.at {
                    ConstraintRef::Row { group, .. } => (groups[group.0].0.clone(), 1.0),
                    ConstraintRef::Bound { var } => {
                        let factor = m.spacings.iter().find(|s| s.var == var).map(|s| s.factor);
                        let group = role.map_or_else(|| a.name.clone(), |r| r.name().into());
                        (group, factor.unwrap_or(1.0))
                    }
                };
                Active {
                    name: a.name.clone(),
                    group,
                    kind: a.kind,
                    role,
                    multiplier: a.multiplier / per_unit,
                }
            })
            .collect()
    }
}

/// The numbers of a physical solution: its energy and what the scene observes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Values {
    #[serde(rename = "E")]
    /// Total energy (κ).
    pub energy: f64,
    #[serde(flatten)]
    /// The observables.
    pub observed: Observed,
}

/// Where the solver stopped on a state that is not a solution: for diagnosis, not a result.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct LastIterate {
    /// Always false: these numbers are not a solution.
    pub is_solution: bool,
    #[serde(rename = "E")]
    /// Total energy (κ) of the last iterate.
    pub energy: Option<f64>,
    #[serde(rename = "E_be")]
    /// Its bending energy (κ).
    pub bending: Option<f64>,
    #[serde(rename = "E_ad")]
    /// Its adhesion energy (κ).
    pub adhesion: Option<f64>,
}

/// One physical state found at a point, as its record lists it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct BranchState {
    /// The branch.
    pub branch: BranchKind,
    /// Its phase.
    pub phase: Phase,
    #[serde(rename = "E")]
    /// Its energy (κ).
    pub energy: f64,
    /// Its wrapped fraction.
    pub wrapped_fraction: f64,
    /// The (first) particle spacing L, where the scene has one.
    #[serde(default, rename = "L", skip_serializing_if = "Option::is_none")]
    pub spacing: Option<f64>,
    /// The lowest state found: the one whose numbers the record gives.
    pub equilibrium: bool,
    /// A local minimum above the equilibrium.
    pub metastable: bool,
}

impl BranchState {
    fn mark(&self) -> Mark {
        Mark {
            energy: self.energy,
            wrapped_fraction: self.wrapped_fraction,
            spacings: self.spacing.into_iter().collect(),
        }
    }
}

fn sphere() -> f64 {
    1.0
}

fn default_thickness() -> f64 {
    DEFAULT_MEMBRANE_THICKNESS
}

fn is_default_thickness(t: &f64) -> bool {
    *t == DEFAULT_MEMBRANE_THICKNESS
}

fn one() -> usize {
    1
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

fn is_sphere(aspect: &f64) -> bool {
    *aspect == 1.0
}

/// One state of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateRecord {
    /// ρ.
    pub rho: f64,
    /// u.
    pub u: f64,
    /// The membrane tension σ̃ the state was computed at (absent: 0).
    #[serde(default, skip_serializing_if = "crate::scene::is_zero")]
    pub sigma: f64,
    /// The spontaneous curvature m̃ the state was computed at (absent: 0).
    #[serde(default, skip_serializing_if = "crate::scene::is_zero")]
    pub spontaneous_curvature: f64,
    /// The particles' aspect α = a/b the state was computed at (absent: 1, spheres).
    #[serde(default = "sphere", skip_serializing_if = "is_sphere")]
    pub aspect: f64,
    /// The bilayer thickness t the state was computed at (absent: the default).
    #[serde(
        default = "default_thickness",
        skip_serializing_if = "is_default_thickness"
    )]
    pub membrane_thickness: f64,
    /// The pair repulsion the state was computed with (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repulsion: Option<Repulsion>,
    /// The particles whose energy the state's is (absent: one).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub particles: usize,
    /// The pinned spacing L (absent: free).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pin_spacing: Option<f64>,
    /// Grid points.
    pub points: usize,
    /// How the state ended.
    pub status: RecordStatus,
    /// The solver's message.
    pub message: String,
    /// What the physical answer is (None if there is none).
    #[serde(default)]
    pub phase: Option<Phase>,
    /// The branch of the physical answer (None if there is none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch: Option<BranchKind>,
    /// Every physical state found at this point, lowest first: the equilibrium (the
    /// record's own numbers) and the metastable states above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub branches: Vec<BranchState>,
    /// The enveloped state's energy at this (ρ, u) (per period for a tube, the whole chain
    /// for a chain), whatever the phase.
    #[serde(default, rename = "E_enveloped")]
    pub energy_enveloped: Option<f64>,
    /// Where the open-neck branch ended below this u, where a continuation found it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch_end: Option<BranchEnd>,
    /// The energy and observables, only for a physical solution.
    #[serde(flatten)]
    pub values: Option<Values>,
    /// SQP iterations.
    pub iterations: usize,
    /// Wall time (s).
    pub time_s: f64,
    /// The largest scaled KKT residual, the stationarity in units of what the arithmetic
    /// resolves ([`crate::sqp::Kkt::scaled`]): at most the solver's tolerance exactly where
    /// the KKT test passed.
    pub kkt: Option<f64>,
    /// The largest residual as computed, and the stationarity's round-off floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt_raw: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The smallest KKT residual the iterations reached, when not converged.
    pub kkt_floor: Option<f64>,
    /// Active constraints with multipliers.
    pub active: Vec<Active>,
    /// Wrapping constraints that are active (the state sits on a limit of the model).
    pub wrapping_limits: Vec<String>,
    /// The discretisation error estimate, when asked for.
    pub error: Option<ErrorEstimate>,
    /// How the state was reached.
    pub path: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The last iterate of a failed solve (never a result).
    pub last_iterate: Option<LastIterate>,
    /// The fingerprint of the settings the state was computed under.
    pub fingerprint: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The solution, to resume from.
    pub checkpoint: Option<Checkpoint>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl StateRecord {
    /// The value of quantity `q` in this state (None where the state lacks it).
    pub(crate) fn quantity(&self, q: Quantity) -> Option<f64> {
        let v = self.values.as_ref()?;
        let o = &v.observed;
        match q {
            Quantity::Energy => Some(v.energy),
            Quantity::Bending => Some(o.bending),
            Quantity::Adhesion => Some(o.adhesion),
            Quantity::WrappedFraction => Some(o.wrapped_fraction),
            Quantity::ContactAngle => o.contact_angle,
            Quantity::NeckRadius => o.neck_radius,
            Quantity::Spacing => o
                .spacing
                .or_else(|| o.chain.as_ref()?.spacings.first().copied()),
            Quantity::Force => o.de_dl,
            Quantity::EnergyPerParticle => Some(o.chain.as_ref()?.energy_per_particle),
            Quantity::Multiplier => {
                Some(o.de_dl.unwrap_or(0.0)).filter(|_| o.spacing.is_some() || o.chain.is_some())
            }
        }
    }

    /// The error bar of `q`, where the state has an error estimate (energies only).
    pub(crate) fn quantity_error(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Energy => self.error.as_ref().map(|e| e.error_bar),
            _ => None,
        }
    }

    /// Whether the state is a physical solution certified by the KKT test.
    pub fn converged(&self) -> bool {
        self.status == RecordStatus::Converged
    }

    /// Whether the state is a physical solution whose numbers are a result: converged, or
    /// stalled (kept, and flagged wherever states are counted).
    pub fn is_result(&self) -> bool {
        matches!(self.status, RecordStatus::Converged | RecordStatus::Stalled)
    }

    /// The record of a state of `spec` (which the state answers; its own spec may differ
    /// by round-off after sub-steps), computed under the settings `fingerprint`: enveloped
    /// where the open-neck branch ended below `spec.u` or where E_env is lower than its
    /// physical state.
    pub fn of<S: Scene>(spec: &Spec<S::Options>, st: &State<S>, fingerprint: &str) -> Self {
        let n = S::particles(&spec.options);
        let particle = S::particle(&spec.options);
        let env = enveloped(particle, spec.rho, spec.u, S::bilayer(&spec.options));
        let ended = st.branch_end.filter(|e| e.above <= spec.u);
        if !S::fits_shells(&spec.options, particle.half_length() + env.distance) {
            return match ended {
                Some(e) => Self::no_envelope::<S>(spec, e, fingerprint),
                None => Self::of_state(spec, st, fingerprint),
            };
        }
        let mut rec = Self::of_state(spec, st, fingerprint);
        let string = S::pinned_envelope(&spec.options);
        let e_env = n as f64 * env.energy + string.map_or(0.0, |s| s.repulsion);
        (rec.branch_end, rec.energy_enveloped) = (st.branch_end, Some(e_env));
        match (ended, rec.energy(), st.verdict()) {
            (Some(end), _, _) => rec.envelop(&env, n, string, &end.describe()),
            (None, Some(e), _) if e_env < e => {
                let why = format!("the open-neck state (E = {e}) lies above the enveloped one");
                rec.envelop(&env, n, string, &why)
            }
            // (No open-neck state: the profile presses on the limits of wrapping, the
            // evidence a continuation's end in envelopment gives.)
            (None, None, Verdict::OnLimits(limits)) => {
                let why = format!(
                    "no open-neck state: the membrane presses on {} wrapping limit(s) ({})",
                    limits.len(),
                    first_names(&limits)
                );
                rec.envelop(&env, n, string, &why)
            }
            _ => {}
        }
        // A state that is not a result carries no energy, the enveloped one's included.
        if !rec.is_result() {
            rec.energy_enveloped = None;
        }
        rec
    }

    /// The record of the states found at `spec` (the answer first, as
    /// [`crate::scene::branches::search`] orders them): the lowest physical state (or the
    /// enveloped one where lower) with every physical state found listed in `branches`.
    pub fn of_states<S: Scene>(
        spec: &Spec<S::Options>,
        states: &[State<S>],
        fingerprint: &str,
    ) -> Self {
        let Some(first) = states.first() else {
            let why = "no state was found".to_string();
            return Self::failed_at::<S>(spec, why, fingerprint);
        };
        let mut rec = Self::of(spec, first, fingerprint);
        let enveloped = rec.phase == Some(Phase::Enveloped);
        let here = states
            .iter()
            .filter(|s| s.is_physical() && s.model.spec.u == spec.u);
        for (k, st) in here.enumerate() {
            let equilibrium = k == 0 && !enveloped;
            // (The answer's observables are the record's own.)
            let observed;
            let o = match (equilibrium, &rec.values) {
                (true, Some(v)) => &v.observed,
                _ => {
                    observed = S::observe(st);
                    &observed
                }
            };
            rec.branches.push(BranchState {
                branch: S::branch(st, o),
                phase: match st.tight_neck() {
                    true => Phase::TightNeck,
                    false => Phase::Open,
                },
                energy: st.solution.objective,
                wrapped_fraction: o.wrapped_fraction,
                spacing: st.spacings().first().copied(),
                equilibrium,
                metastable: !equilibrium,
            });
        }
        if let (true, Some(v)) = (enveloped, &rec.values) {
            rec.branches.insert(0, Self::enveloped_entry(v));
        }
        rec
    }

    /// The enveloped state as the equilibrium entry of `branches`.
    fn enveloped_entry(v: &Values) -> BranchState {
        BranchState {
            branch: BranchKind::Enveloped,
            phase: Phase::Enveloped,
            energy: v.energy,
            wrapped_fraction: v.observed.wrapped_fraction,
            spacing: v.observed.spacing,
            equilibrium: true,
            metastable: false,
        }
    }

    /// Join the states `other` (a record of the same point, reached another way) found to
    /// this record's list, as metastable where not already in it.
    pub fn merge_branches(&mut self, other: &StateRecord) {
        for b in &other.branches {
            if !self.branches.iter().any(|a| a.mark().same(&b.mark())) {
                self.branches.push(BranchState {
                    equilibrium: false,
                    metastable: true,
                    ..b.clone()
                });
            }
        }
        self.branches.sort_by(|a, b| a.energy.total_cmp(&b.energy));
    }

    /// Whether `other` (a record of the same point) answers with the same state as this.
    pub fn same_answer(&self, other: &StateRecord) -> bool {
        let eq = |r: &StateRecord| r.branches.iter().find(|b| b.equilibrium).map(|b| b.mark());
        match (eq(self), eq(other)) {
            (Some(a), Some(b)) => a.same(&b),
            _ => false,
        }
    }

    /// Whether the equilibrium changes branch by a jump between this record and `next` (a
    /// neighbouring point): to or from the enveloped state, or to a branch that coexists
    /// with the other at one of the two points (listed there as metastable). A branch that
    /// only changes its label as it wraps on (partial to deep at x = 0.8) is not a jump.
    pub fn jumps_to(&self, next: &StateRecord) -> bool {
        let (Some(a), Some(b)) = (self.branch, next.branch) else {
            return false;
        };
        let lists = |r: &StateRecord, k: BranchKind| {
            r.branches.iter().any(|m| m.metastable && m.branch == k)
        };
        let enveloped = (a == BranchKind::Enveloped) != (b == BranchKind::Enveloped);
        a != b && (enveloped || lists(self, b) || lists(next, a))
    }

    /// The lowest metastable state found (None if none).
    pub fn lowest_metastable(&self) -> Option<&BranchState> {
        self.branches.iter().find(|b| b.metastable)
    }

    /// Past the end of the open-neck branch where the enveloped state does not fit (a
    /// pinned spacing below the shells' diameter): no physical state.
    fn no_envelope<S: Scene>(spec: &Spec<S::Options>, end: BranchEnd, fingerprint: &str) -> Self {
        let why = format!(
            "{}, and the enveloped particles do not fit the pinned spacing (L < 2(a + d*)): \
             no physical state",
            end.describe()
        );
        let mut rec = Self::failed_at::<S>(spec, why, fingerprint);
        rec.branch_end = Some(end);
        rec
    }

    /// The enveloped record of `spec` past a branch end a sweep found below it (no solve).
    pub fn past_end<S: Scene>(spec: &Spec<S::Options>, end: BranchEnd, fingerprint: &str) -> Self {
        let particle = S::particle(&spec.options);
        let (env, particles) = (
            enveloped(particle, spec.rho, spec.u, S::bilayer(&spec.options)),
            S::particles(&spec.options),
        );
        if !S::fits_shells(&spec.options, particle.half_length() + env.distance) {
            return Self::no_envelope::<S>(spec, end, fingerprint);
        }
        let mut rec = Self::failed_at::<S>(spec, String::new(), fingerprint);
        let string = S::pinned_envelope(&spec.options);
        rec.energy_enveloped =
            Some(particles as f64 * env.energy + string.map_or(0.0, |s| s.repulsion));
        rec.branch_end = Some(end);
        rec.path = vec![format!("{} (found by the sweep below)", end.describe())];
        rec.envelop(&env, particles, string, &end.describe());
        rec
    }

    /// Make this the record of the enveloped state of `n` particles, saying why; at a
    /// pinned spacing (`string`) with its L, its repulsion and dE/dL.
    fn envelop(&mut self, env: &Enveloped, n: usize, string: Option<PinnedEnvelope>, why: &str) {
        self.status = RecordStatus::Converged;
        self.phase = Some(Phase::Enveloped);
        self.branch = Some(BranchKind::Enveloped);
        self.message = format!(
            "{why}: enveloped (a closed shell at d* = {:.3e} R, E_env = {} per particle)",
            env.distance, env.energy
        );
        let mut observed = Observed::enveloped(env, n);
        if let Some(s) = string {
            (observed.spacing, observed.de_dl) = (Some(s.spacing), Some(s.de_dl));
            observed.repulsion = s.repulsion;
        }
        self.values = Some(Values {
            energy: n as f64 * env.energy + observed.repulsion,
            observed,
        });
        (self.kkt, self.kkt_raw, self.kkt_floor) = (None, None, None);
        self.last_iterate = None;
        self.active.clear();
        self.wrapping_limits.clear();
        self.path.push(self.message.clone());
    }

    /// The record of the state itself (open or tight neck, or not physical).
    fn of_state<S: Scene>(spec: &Spec<S::Options>, st: &State<S>, fingerprint: &str) -> Self {
        let sol = &st.solution;
        let verdict = st.verdict();
        // (A state the KKT test did not certify: its scaled residual above tolerance.)
        let uncertified = sol
            .kkt
            .is_some_and(|k| k.tolerance > 0.0 && k.scaled() > k.tolerance);
        let status = match verdict {
            Verdict::OnLimits(_) => RecordStatus::OnWrappingLimit,
            Verdict::Physical if uncertified => RecordStatus::Stalled,
            _ => sol.status.into(),
        };
        let physical = verdict == Verdict::Physical;
        let o = S::observe(st);
        let branch = physical.then(|| S::branch(st, &o));
        let last_iterate = (!physical).then(|| LastIterate {
            is_solution: false,
            energy: finite(sol.objective),
            bending: finite(o.bending),
            adhesion: finite(o.adhesion),
        });
        let values = physical.then_some(Values {
            energy: sol.objective,
            observed: o,
        });
        let mut rec = Self {
            rho: spec.rho,
            u: spec.u,
            sigma: 0.0,
            spontaneous_curvature: 0.0,
            aspect: 1.0,
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            repulsion: None,
            particles: 1,
            pin_spacing: None,
            points: spec.points,
            status,
            message: sol.message.clone(),
            phase: physical.then_some(match st.tight_neck() {
                true => Phase::TightNeck,
                false => Phase::Open,
            }),
            branch,
            branches: Vec::new(),
            energy_enveloped: None,
            branch_end: None,
            values,
            iterations: sol.iterations,
            time_s: 0.0,
            kkt: sol.kkt.map(|k| k.scaled()),
            kkt_raw: sol.kkt.map(|k| k.max()),
            kkt_floor: sol.kkt.map(|k| k.stationarity_floor).filter(|&f| f > 0.0),
            active: Active::of(st),
            wrapping_limits: st.wrapping_limits(),
            error: None,
            path: st.path.clone(),
            last_iterate,
            fingerprint: fingerprint.into(),
            checkpoint: physical.then(|| st.checkpoint()),
        };
        rec.place::<S>(spec);
        rec
    }

    /// Set the coordinates of `spec` on this record (those besides ρ and u).
    pub fn place<S: Scene>(&mut self, spec: &Spec<S::Options>) {
        let o = &spec.options;
        self.sigma = S::sigma(o);
        self.spontaneous_curvature = S::spontaneous_curvature(o);
        self.aspect = S::particle(o).aspect;
        self.membrane_thickness = S::membrane_thickness(o);
        self.repulsion = S::repulsion(o);
        self.particles = S::particles(o);
        self.pin_spacing = S::pinned_envelope(o).map(|p| p.spacing);
    }

    /// The record of `spec` where no start could be solved.
    pub fn failed_at<S: Scene>(
        spec: &Spec<S::Options>,
        message: String,
        fingerprint: &str,
    ) -> Self {
        let mut rec = Self::failed(spec.rho, spec.u, spec.points, message, fingerprint);
        rec.place::<S>(spec);
        rec
    }

    /// The state's coordinate along `axis` (None where it has none: no repulsion).
    pub fn at(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::Rho => Some(self.rho),
            Axis::U => Some(self.u),
            Axis::Sigma => Some(self.sigma),
            Axis::SpontaneousCurvature => Some(self.spontaneous_curvature),
            Axis::Aspect => Some(self.aspect),
            Axis::MembraneThickness => Some(self.membrane_thickness),
            Axis::RepulsionStrength => self.repulsion.map(|r| r.strength),
            Axis::RepulsionRange => self.repulsion.map(|r| r.range),
            Axis::Particles => Some(self.particles as f64),
            Axis::PinSpacing => self.pin_spacing,
        }
    }

    /// The record of a state no start could produce.
    pub fn failed(rho: f64, u: f64, points: usize, message: String, fingerprint: &str) -> Self {
        Self {
            rho,
            u,
            sigma: 0.0,
            spontaneous_curvature: 0.0,
            aspect: 1.0,
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            repulsion: None,
            particles: 1,
            pin_spacing: None,
            points,
            status: RecordStatus::Failed,
            message,
            phase: None,
            branch: None,
            branches: Vec::new(),
            energy_enveloped: None,
            branch_end: None,
            values: None,
            iterations: 0,
            time_s: 0.0,
            kkt: None,
            kkt_raw: None,
            kkt_floor: None,
            active: Vec::new(),
            wrapping_limits: Vec::new(),
            error: None,
            path: Vec::new(),
            last_iterate: None,
            fingerprint: fingerprint.into(),
            checkpoint: None,
        }
    }

    /// The energy of a physical solution (None otherwise).
    pub fn energy(&self) -> Option<f64> {
        self.values.as_ref().map(|v| v.energy)
    }

    /// Say in the message of a state on a wrapping limit what that means and what to try.
    pub fn explain_limits(&mut self) {
        if self.wrapping_limits.is_empty() {
            return;
        }
        let n = self.wrapping_limits.len();
        self.message = format!(
            "{}; on {n} wrapping limit(s) ({}): no physical state (open necks, no \
             fold-back) was found at this (ρ, u) — at large u and ρ the necks close and the \
             free membrane collapses onto the wrapped particle (docs/reliability.md, \
             \"Stability at the extremes\"); lower u, or sweep u upwards from a physical \
             state to find where the physical branch ends",
            self.message,
            first_names(&self.wrapping_limits)
        );
    }
}

/// How many constraint names a message lists before it says "…".
const NAMES_LISTED: usize = 3;

/// The first [`NAMES_LISTED`] of `names`, joined, with "…" where there are more.
fn first_names(names: &[String]) -> String {
    let first = names[..names.len().min(NAMES_LISTED)].join(", ");
    match names.len() > NAMES_LISTED {
        true => format!("{first}, …"),
        false => first,
    }
}
