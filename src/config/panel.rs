//! The panels a study config asks for: what each draws (its kind, in Rust) from which sweeps
//! and states (numbers, in the config). A panel that refers to a sweep, a derived quantity
//! or a state the study does not have is refused when the config is read.

use super::{Axis, SceneKind, Study, Values};
use serde::{Deserialize, Serialize};

/// A quantity of a state that panels plot, named as its column in results.csv.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    #[serde(rename = "E")]
    Energy,
    #[serde(rename = "E_be")]
    Bending,
    #[serde(rename = "E_ad")]
    Adhesion,
    WrappedFraction,
    #[serde(rename = "contact_angle_deg")]
    ContactAngle,
    NeckRadius,
    #[serde(rename = "L")]
    Spacing,
    #[serde(rename = "dE_dL")]
    Force,
    #[serde(rename = "E_per_particle")]
    EnergyPerParticle,
    /// The multiplier of the spacing's bound: dE/dL where L is held, 0 where it is free.
    Multiplier,
}

/// A reference line a panel may add.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Line {
    /// y = 0.
    Zero,
    /// The contact limit ρ → 0 of the single particle: E = 0 below u = 2, 4π(2 − u) above.
    ContactLimit,
    /// The bending density of bound spherical membrane, e_be = 4πκ/R.
    BendingBound,
}

/// An energy density along the axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Density {
    EBe,
    EAd,
    E,
}

/// One state of a sweep (ρ defaults to the sweep's first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateRef {
    pub sweep: String,
    #[serde(default)]
    pub rho: Option<f64>,
    pub u: f64,
    /// Its title in a view.
    #[serde(default)]
    pub title: Option<String>,
}

/// The contact limit ρ → 0 of a diagram's lines, extrapolated at each value from branches
/// at three ρ in a geometric sequence (e.g. 0.01, 0.005, 0.0025).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLimit {
    pub rho: Vec<f64>,
    /// Points of those branches (default the sweep's: small ρ needs more).
    #[serde(default)]
    pub points: Option<usize>,
    /// The values extrapolated at (default the diagram's).
    #[serde(default)]
    pub values: Option<Values>,
}

/// A reference case of the convergence study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub scene: SceneKind,
    pub rho: f64,
    #[serde(default)]
    pub graded: bool,
    #[serde(default)]
    pub particles: Option<usize>,
    /// Fewest points of the case (default: the scene's minimum).
    #[serde(default)]
    pub min_points: Option<usize>,
}

/// What a panel draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Panel {
    /// The Morse potential V(d)/U against d/ρ (analytic).
    Potential,
    /// A quantity of a sweep's states against a key it varies (`x`, default u), one curve
    /// per value of the other keys it varies (ρ: all of the sweep's, or those listed).
    Curves {
        sweep: String,
        y: Quantity,
        #[serde(default = "along_u")]
        x: Axis,
        #[serde(default)]
        rho: Option<Vec<f64>>,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// A derived quantity against a key its sweeps vary (`x`, default u) with its error
    /// bars, one curve per value of the other keys.
    Derived {
        derived: String,
        #[serde(default = "along_u")]
        x: Axis,
        #[serde(default)]
        rho: Option<Vec<f64>>,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// Profiles of states at one ρ: a single particle's overlaid with the particle, a tube's
    /// periods stacked, chains side by side.
    Profiles {
        sweep: String,
        #[serde(default)]
        rho: Option<f64>,
        u: Vec<f64>,
        /// Largest r drawn for a single particle (R).
        #[serde(default)]
        r_max: Option<f64>,
    },
    /// An energy density against z for states of a sweep (ρ × u listed, or all).
    Densities {
        sweep: String,
        density: Density,
        #[serde(default)]
        rho: Option<Vec<f64>>,
        #[serde(default)]
        u: Option<Vec<f64>>,
        #[serde(default)]
        z_max: Option<f64>,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// Shaded 3D views of states side by side, with OBJ meshes.
    Views3d { states: Vec<StateRef> },
    /// Chains: E_np/n against n next to (E_1p + (n − 1)E_tube)/n and E_tube.
    ChainEnergy {
        chains: Vec<String>,
        single: String,
        tube: String,
        u: Vec<f64>,
        #[serde(default)]
        rho: Option<f64>,
    },
    /// Chains: E_np − E_(n−1)p − E_tube against n.
    ChainIncrement {
        chains: Vec<String>,
        single: String,
        tube: String,
        u: Vec<f64>,
        #[serde(default)]
        rho: Option<f64>,
    },
    /// Chains: the spacings L_k along each chain.
    ChainSpacings {
        chains: Vec<String>,
        u: Vec<f64>,
        #[serde(default)]
        rho: Option<f64>,
    },
    /// Tube optima of several sweeps (spacing free, pinned) side by side at the u listed
    /// (default: every u of the first), with their active constraints and multipliers: a
    /// table, and the same as a picture.
    ConstraintTable {
        sweeps: Vec<String>,
        #[serde(default)]
        u: Option<Vec<f64>>,
    },
    /// The interaction at one ρ: E_tube(L) − E_tube(L*) of a sweep over `pin_spacing`, one
    /// curve per u, every L its equilibrium (jumps as breaks, enveloped stretches dashed,
    /// metastable states as markers), with the free optimum L* of the sweep `free`, the hard
    /// core and the tangent of slope dE/dL at L = 2R.
    Interaction {
        sweep: String,
        free: String,
        rho: f64,
        /// The largest L drawn (default: all of the sweep's).
        #[serde(default)]
        l_max: Option<f64>,
    },
    /// The free optimum against u (sweep `sweep`, spacing free): L* and the hard core's
    /// multiplier dE/dL (0 where L is free) per ρ, with the u where L leaves 2R.
    Bound {
        sweep: String,
        #[serde(default)]
        rho: Option<Vec<f64>>,
    },
    /// The wrapping phase diagram over (log ρ, u): the single sweep's states by class, the
    /// lines between classes with brackets, the tube's L leaving 2R, ΔE contours.
    Phases {
        single: String,
        tube: String,
        derived: String,
        #[serde(default)]
        levels: Vec<f64>,
        /// The ρ of the diagram's columns (default the tube sweep's): a list or a range;
        /// with `along`, the one ρ of the diagram.
        #[serde(default)]
        rho: Option<Values>,
        /// The key the columns vary in place of ρ (one of [`DIAGRAM_KEYS`]), at `values`.
        #[serde(default)]
        along: Option<Axis>,
        /// The values of `along`: a list or a range.
        #[serde(default)]
        values: Option<Values>,
    },
    /// Where the tube's gain vanishes for tight necks: per membrane thickness and ρ the u
    /// from which ΔE = 0, against ρ and in the (ρ, t) plane.
    Gain {
        /// The tube sweep whose points and options are used.
        tube: String,
        /// The thicknesses t (R).
        thickness: Vec<f64>,
        rho: Values,
        /// The u whose lines of vanishing gain are drawn in the (ρ, t) plane.
        levels: Vec<f64>,
    },
    /// A quantity of several sweeps against u at one ρ, a curve per sweep with its label
    /// (e.g. one sweep per tension).
    Compare {
        sweeps: Vec<String>,
        labels: Vec<String>,
        y: Quantity,
        rho: f64,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// A quantity of several sweeps at one u against a parameter that differs between them
    /// (sweep k has the value x[k], e.g. the particles' aspect), a curve per ρ.
    Scan {
        sweeps: Vec<String>,
        x: Vec<f64>,
        y: Quantity,
        u: f64,
        rho: Vec<f64>,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// Several derived quantities at one u against a parameter (derived quantity k has the
    /// value x[k]), a curve per ρ.
    ScanDerived {
        derived: Vec<String>,
        x: Vec<f64>,
        u: f64,
        rho: Vec<f64>,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// Several derived quantities against u at one ρ, a curve per quantity with its label.
    CompareDerived {
        derived: Vec<String>,
        labels: Vec<String>,
        rho: f64,
        #[serde(default)]
        lines: Vec<Line>,
    },
    /// The single particle's wrapping diagram over (key, u): per (ρ, value of `along`) its
    /// branches (the one from weak wrapping, and past its jump the deeply wrapped one)
    /// followed over u, with their ends and crossings bracketed to 1e-3; drawn as E and x
    /// against u at `branches_rho` for the values `branches`, and as the (key, u) diagram of
    /// each ρ.
    Transitions {
        /// The single-particle sweep whose points, other keys and solver settings are used.
        sweep: String,
        rho: Vec<f64>,
        /// The key the diagram runs along: sigma, spontaneous_curvature, aspect or
        /// membrane_thickness.
        along: Axis,
        /// Its values: a list or a range.
        values: Values,
        /// The branches are followed from u[0] to u[1].
        u: [f64; 2],
        branches_rho: f64,
        branches: Vec<f64>,
        /// The lines' contact limit, drawn dashed (none: not drawn).
        #[serde(default)]
        contact_limit: Option<ContactLimit>,
    },
    /// Speed against accuracy: cold solves against the number of points and the tolerance.
    Convergence {
        u: f64,
        points: Vec<usize>,
        tolerances: Vec<f64>,
        tolerance_points: usize,
        cases: Vec<Case>,
    },
}

fn along_u() -> Axis {
    Axis::U
}

/// A panel: its file name, its caption (for the figure's README), optional axis labels in
/// rich text (`E_{tube} − E_{1p} (κ)`) and what it draws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PanelConfig {
    pub name: String,
    pub caption: String,
    pub x_label: Option<String>,
    pub y_label: Option<String>,
    pub kind: Panel,
}

impl PanelConfig {
    /// The x-axis label: the config's, or `default`.
    pub fn x_label(&self, default: &str) -> String {
        self.x_label.clone().unwrap_or_else(|| default.into())
    }

    /// The y-axis label: the config's, or `default`.
    pub fn y_label(&self, default: &str) -> String {
        self.y_label.clone().unwrap_or_else(|| default.into())
    }
}

/// A reason a panel is refused: the key within the panel and why.
type Refusal = (String, String);

fn refuse(key: &str, why: impl Into<String>) -> Refusal {
    (format!(".{key}"), why.into())
}

impl PanelConfig {
    /// A `[[panel]]` table: `name`, `caption` and the kind's keys, checked against the study.
    pub fn from_table(mut table: toml::Table, study: &Study) -> Result<Self, Refusal> {
        let mut text = |key: &str| match table.remove(key) {
            Some(toml::Value::String(s)) => Ok(Some(s)),
            Some(other) => Err(refuse(key, format!("must be a string, not {other}"))),
            None => Ok(None),
        };
        let name = text("name")?.ok_or_else(|| refuse("name", "missing (required)"))?;
        let caption = text("caption")?.unwrap_or_default();
        let (x_label, y_label) = (text("x_label")?, text("y_label")?);
        let kind: Panel = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| (String::new(), e.message().replace('\n', "; ")))?;
        kind.check(study)?;
        Ok(Self {
            name,
            caption,
            x_label,
            y_label,
            kind,
        })
    }
}

/// The sweep called `name` of the study, or a refusal naming the key and the sweeps there are.
fn sweep<'a>(
    study: &'a Study,
    key: &str,
    name: &str,
) -> Result<&'a crate::config::NamedSweep, Refusal> {
    study.sweep(name).ok_or_else(|| {
        let known: Vec<&str> = study.sweeps.iter().map(|s| s.name.as_str()).collect();
        refuse(
            key,
            format!(
                "`{name}` is not a sweep of this study ({})",
                known.join(", ")
            ),
        )
    })
}

/// Check that sweep `name` tells its states apart by (ρ, u) alone (and the key `along`
/// where the panel has one), as the panels that pick states by (ρ, u) need.
fn by_rho_u(study: &Study, key: &str, name: &str, along: Option<Axis>) -> Result<(), Refusal> {
    let s = sweep(study, key, name)?;
    let told = s.config.told_apart();
    let beside = told
        .iter()
        .filter(|a| !matches!(a, Axis::Rho | Axis::U) && Some(**a) != along);
    let extra: Vec<&str> = beside.map(|a| a.key()).collect();
    match extra.is_empty() {
        true => Ok(()),
        false => Err(refuse(
            key,
            format!(
                "picks states by (ρ, u), but sweep `{name}` also varies {}: draw it with a \
                 `curves` panel (x = the key to plot against), or give this panel a sweep that \
                 varies only ρ and u",
                extra.join(", ")
            ),
        )),
    }
}

/// Check that `x` is an axis the states `told` apart are told apart by.
fn varies(key: &str, what: &str, told: &[Axis], x: Axis) -> Result<(), Refusal> {
    match told.contains(&x) {
        true => Ok(()),
        false => {
            let keys: Vec<&str> = told.iter().map(|a| a.key()).collect();
            Err(refuse(
                key,
                format!(
                    "{what} does not vary {} (it varies {})",
                    x.key(),
                    keys.join(", ")
                ),
            ))
        }
    }
}

/// Check that sweep `name` has every state (ρ, u) asked for (ρ None: its first) and tells
/// its states apart by (ρ, u) alone.
fn has_states(
    study: &Study,
    key: &str,
    name: &str,
    rho: &[Option<f64>],
    us: &[f64],
) -> Result<(), Refusal> {
    by_rho_u(study, key, name, None)?;
    has_rhos(study, key, name, rho, us)
}

/// Check that sweep `name` has every ρ and u asked for (ρ None: its first).
fn has_rhos(
    study: &Study,
    key: &str,
    name: &str,
    rho: &[Option<f64>],
    us: &[f64],
) -> Result<(), Refusal> {
    let s = sweep(study, key, name)?;
    let (rhos, uss) = (s.config.model.rho.values(), s.config.model.u.values());
    for r in rho.iter().map(|r| r.or(rhos.first().copied())) {
        let r = r.unwrap_or(f64::NAN);
        if !rhos.contains(&r) {
            return Err(refuse(
                key,
                format!("asks for ρ = {r}, which sweep `{name}` lacks (its ρ: {rhos:?})"),
            ));
        }
        if let Some(u) = us.iter().find(|u| !uss.contains(u)) {
            let why = format!(
                "asks for the state ρ = {r}, u = {u}, which sweep `{name}` lacks (its u: {uss:?})"
            );
            return Err(refuse(key, why));
        }
    }
    Ok(())
}

/// Check that sweep `name` is of scene `kind`.
fn is_scene(study: &Study, key: &str, name: &str, kind: SceneKind) -> Result<(), Refusal> {
    let s = sweep(study, key, name)?;
    match s.config.scene.kind == kind {
        true => Ok(()),
        false => Err(refuse(
            key,
            format!(
                "`{name}` is a {} sweep, not a {kind} one",
                s.config.scene.kind
            ),
        )),
    }
}

impl Panel {
    fn check(&self, study: &Study) -> Result<(), Refusal> {
        let opt = |r: &Option<Vec<f64>>| {
            r.clone()
                .map_or(vec![None], |r| r.into_iter().map(Some).collect())
        };
        match self {
            Panel::Potential | Panel::Convergence { .. } => Ok(()),
            Panel::Interaction {
                sweep: s,
                free,
                rho,
                ..
            } => {
                is_scene(study, "sweep", s, SceneKind::Tube)?;
                is_scene(study, "free", free, SceneKind::Tube)?;
                has_rhos(study, "sweep", s, &[Some(*rho)], &[])?;
                has_rhos(study, "free", free, &[Some(*rho)], &[])?;
                let told = sweep(study, "sweep", s)?.config.told_apart();
                varies("sweep", &format!("sweep `{s}`"), &told, Axis::PinSpacing)
            }
            Panel::Bound { sweep: s, rho } => {
                is_scene(study, "sweep", s, SceneKind::Tube)?;
                has_rhos(study, "sweep", s, &opt(rho), &[])
            }
            Panel::Curves {
                sweep: s, rho, x, ..
            } => {
                has_rhos(study, "sweep", s, &opt(rho), &[])?;
                let told = sweep(study, "sweep", s)?.config.told_apart();
                varies("x", &format!("sweep `{s}`"), &told, *x)
            }
            Panel::Derived { derived, x, .. } => {
                is_derived(study, derived)?;
                let d = study.derived.iter().find(|d| d.name == *derived);
                let told = d.map_or(Vec::new(), |d| d.axes().to_vec());
                varies("x", &format!("derived `{derived}`"), &told, *x)
            }
            Panel::Compare { .. }
            | Panel::CompareDerived { .. }
            | Panel::Scan { .. }
            | Panel::ScanDerived { .. } => self.check_beyond(study),
            Panel::Transitions { .. } | Panel::Phases { .. } | Panel::Gain { .. } => {
                self.check_diagram(study)
            }
            Panel::Profiles {
                sweep: s, rho, u, ..
            } => has_states(study, "u", s, &[*rho], u),
            Panel::Densities {
                sweep: s, rho, u, ..
            } => has_states(study, "u", s, &opt(rho), u.as_deref().unwrap_or(&[])),
            Panel::Views3d { states } => states
                .iter()
                .try_for_each(|t| has_states(study, "states", &t.sweep, &[t.rho], &[t.u])),
            Panel::ChainEnergy {
                chains,
                single,
                tube,
                u,
                rho,
            }
            | Panel::ChainIncrement {
                chains,
                single,
                tube,
                u,
                rho,
            } => {
                is_scene(study, "single", single, SceneKind::Single)?;
                is_scene(study, "tube", tube, SceneKind::Tube)?;
                has_states(study, "single", single, &[*rho], u)?;
                has_states(study, "tube", tube, &[*rho], u)?;
                check_chains(study, chains, *rho, u)
            }
            Panel::ChainSpacings { chains, u, rho } => check_chains(study, chains, *rho, u),
            Panel::ConstraintTable { sweeps, .. } => sweeps.iter().try_for_each(|s| {
                is_scene(study, "sweeps", s, SceneKind::Tube)?;
                by_rho_u(study, "sweeps", s, None)
            }),
        }
    }
}

impl Panel {
    /// The checks of the kinds that compare sweeps or compute their own branches.
    fn check_beyond(&self, study: &Study) -> Result<(), Refusal> {
        match self {
            Panel::Compare {
                sweeps,
                labels,
                rho,
                ..
            } => {
                one_each(("labels", "labels"), labels.len(), sweeps.len(), "sweeps")?;
                sweeps
                    .iter()
                    .try_for_each(|s| has_states(study, "sweeps", s, &[Some(*rho)], &[]))
            }
            Panel::CompareDerived {
                derived, labels, ..
            } => {
                one_each(("labels", "labels"), labels.len(), derived.len(), "derived")?;
                derived.iter().try_for_each(|d| is_derived(study, d))
            }
            Panel::Scan {
                sweeps, x, u, rho, ..
            } => {
                one_each(("x", "values"), x.len(), sweeps.len(), "sweeps")?;
                let rho: Vec<Option<f64>> = rho.iter().copied().map(Some).collect();
                sweeps
                    .iter()
                    .try_for_each(|s| has_states(study, "sweeps", s, &rho, &[*u]))
            }
            Panel::ScanDerived { derived, x, .. } => {
                one_each(("x", "values"), x.len(), derived.len(), "derived")?;
                derived.iter().try_for_each(|d| is_derived(study, d))
            }
            _ => Ok(()),
        }
    }

    /// The checks of the diagrams, which follow branches of their own.
    fn check_diagram(&self, study: &Study) -> Result<(), Refusal> {
        match self {
            Panel::Transitions {
                sweep: s,
                rho,
                along,
                values,
                u,
                branches_rho,
                branches,
                contact_limit,
            } => {
                is_scene(study, "sweep", s, SceneKind::Single)?;
                let base = &sweep(study, "sweep", s)?.config;
                check_along(base, *along, &values.values())?;
                check_span(rho, *u, *branches_rho)?;
                if let Some(c) = contact_limit {
                    check_contact_limit(base, *along, c)?;
                }
                let values = values.values();
                match branches.iter().find(|v| !values.contains(v)) {
                    Some(v) => Err(refuse(
                        "branches",
                        format!("{v} is not among values = {values:?}"),
                    )),
                    None => Ok(()),
                }
            }
            Panel::Phases {
                single,
                tube,
                derived,
                rho,
                along,
                values,
                ..
            } => {
                if let Some(r) = rho {
                    check_rho(r)?;
                }
                is_scene(study, "single", single, SceneKind::Single)?;
                is_scene(study, "tube", tube, SceneKind::Tube)?;
                let base = &sweep(study, "tube", tube)?.config;
                check_phases_along(base, rho.as_ref(), (*along, values.as_ref()))?;
                by_rho_u(study, "single", single, *along)?;
                by_rho_u(study, "tube", tube, *along)?;
                is_derived(study, derived)
            }
            Panel::Gain {
                tube,
                thickness,
                rho,
                levels,
            } => {
                is_scene(study, "tube", tube, SceneKind::Tube)?;
                check_gain(
                    &sweep(study, "tube", tube)?.config,
                    thickness,
                    (rho, levels),
                )
            }
            _ => Ok(()),
        }
    }
}

/// Check that `name` is a derived quantity of the study.
fn is_derived(study: &Study, name: &str) -> Result<(), Refusal> {
    match study.derived.iter().any(|d| d.name == name) {
        true => Ok(()),
        false => Err(refuse(
            "derived",
            format!("`{name}` is not a derived quantity of this study"),
        )),
    }
}

/// Check that the list `field` (its items called `what`) has one item for each of the
/// `entries` entries of `key` (a label per curve, a value of x per scanned sweep).
fn one_each(
    (field, what): (&str, &str),
    given: usize,
    entries: usize,
    key: &str,
) -> Result<(), Refusal> {
    match given == entries {
        true => Ok(()),
        false => Err(refuse(
            field,
            format!("has {given} {what} for {entries} entries of `{key}` (one each)"),
        )),
    }
}

/// The keys a single particle's transitions can be followed along: a tension, a
/// spontaneous curvature, a shape and a thickness are options of the single scene (ρ has
/// its own list; u is the followed key).
const DIAGRAM_KEYS: [Axis; 4] = [
    Axis::Sigma,
    Axis::SpontaneousCurvature,
    Axis::Aspect,
    Axis::MembraneThickness,
];

/// Check a phase diagram's `along` and `values`: both or neither; with them one ρ, and
/// the key and values as [`check_along`] wants them.
fn check_phases_along(
    base: &crate::config::Config,
    rho: Option<&Values>,
    (along, values): (Option<Axis>, Option<&Values>),
) -> Result<(), Refusal> {
    match (along, values) {
        (None, None) => Ok(()),
        (Some(_), None) => Err(refuse("values", "is needed with `along`")),
        (None, Some(_)) => Err(refuse("along", "is needed with `values`")),
        (Some(a), Some(v)) => {
            if rho.is_none_or(|r| r.values().len() != 1) {
                let why = format!(
                    "must be one ρ with `along` (the columns are values of {})",
                    a.key()
                );
                return Err(refuse("rho", why));
            }
            check_along(base, a, &v.values())
        }
    }
}

/// Check a diagram's key and values: a key of [`DIAGRAM_KEYS`], each value one the sweep
/// accepts at that key (as its config would be validated).
fn check_along(base: &crate::config::Config, along: Axis, values: &[f64]) -> Result<(), Refusal> {
    if !DIAGRAM_KEYS.contains(&along) {
        let keys: Vec<&str> = DIAGRAM_KEYS.iter().map(|a| a.key()).collect();
        let why = format!(
            "must be one of {} (a key of the single scene)",
            keys.join(", ")
        );
        return Err(refuse("along", why));
    }
    for &v in values {
        let mut c = base.clone();
        along.set(&mut c, v);
        c.validate("panel")
            .map_err(|e| refuse("values", format!("{v}: {}", e.reason)))?;
    }
    Ok(())
}

/// Check a contact limit: three ρ in (0, 1], each the last over the same ratio; points as
/// a sweep's; its values as the diagram's.
fn check_contact_limit(
    base: &crate::config::Config,
    along: Axis,
    c: &ContactLimit,
) -> Result<(), Refusal> {
    let geometric = c.rho.len() == 3
        && c.rho.iter().all(|&r| r > 0.0 && r <= 1.0)
        && c.rho[0] > c.rho[1]
        && ((c.rho[0] / c.rho[1]) / (c.rho[1] / c.rho[2]) - 1.0).abs() < GEOMETRIC;
    if !geometric {
        let why = format!(
            "{:?} is not three decreasing ρ in (0, 1] of one ratio",
            c.rho
        );
        return Err(refuse("contact_limit.rho", why));
    }
    if let Some(n) = c.points {
        let mut cfg = base.clone();
        cfg.grid.points = n;
        cfg.validate("panel")
            .map_err(|e| refuse("contact_limit.points", format!("{n}: {}", e.reason)))?;
    }
    match &c.values {
        Some(v) => check_along(base, along, &v.values()),
        None => Ok(()),
    }
}

/// Check a gain map: each thickness as the tube sweep would take it, ρ in (0, 1], finite
/// levels.
fn check_gain(
    base: &crate::config::Config,
    thickness: &[f64],
    (rho, levels): (&Values, &[f64]),
) -> Result<(), Refusal> {
    check_along(base, Axis::MembraneThickness, thickness)
        .map_err(|(_, why)| refuse("thickness", why))?;
    check_rho(rho)?;
    match levels.iter().all(|l| l.is_finite()) && !levels.is_empty() {
        true => Ok(()),
        false => Err(refuse("levels", "needs at least one finite u")),
    }
}

/// Three ρ are one geometric sequence when their two ratios agree to this (relative): the
/// round-off of values written with a few digits.
const GEOMETRIC: f64 = 1e-6;

/// Check the ρ of a diagram's columns: as a sweep's ρ, in (0, 1].
fn check_rho(rho: &Values) -> Result<(), Refusal> {
    let in_range = |r: f64| match r > 0.0 && r <= 1.0 {
        true => Ok(()),
        false => Err("must be in (0, 1]"),
    };
    crate::config::check_values("panel", "rho", rho, in_range).map_err(|e| {
        let v = e.value.map_or(String::new(), |v| format!("{v}: "));
        refuse("rho", format!("{v}{}", e.reason))
    })
}

/// Check a diagram's span of u and the ρ its branches are drawn at.
fn check_span(rho: &[f64], u: [f64; 2], branches_rho: f64) -> Result<(), Refusal> {
    if !(u[0].is_finite() && u[0] > 0.0 && u[1] > u[0]) {
        return Err(refuse(
            "u",
            format!("{u:?} is not a span [start, end] with 0 < start < end"),
        ));
    }
    match rho.contains(&branches_rho) {
        true => Ok(()),
        false => Err(refuse(
            "branches_rho",
            format!("{branches_rho} is not among rho = {rho:?}"),
        )),
    }
}

fn check_chains(
    study: &Study,
    chains: &[String],
    rho: Option<f64>,
    u: &[f64],
) -> Result<(), Refusal> {
    // (A chain sweep may vary n besides ρ and u: the panels read n from each state.)
    for c in chains {
        is_scene(study, "chains", c, SceneKind::Chain)?;
        let told = sweep(study, "chains", c)?.config.told_apart();
        let other = told
            .iter()
            .find(|a| !matches!(a, Axis::Rho | Axis::U | Axis::Particles));
        if let Some(a) = other {
            let why = format!("sweep `{c}` varies {} besides ρ, u and particles", a.key());
            return Err(refuse("chains", why));
        }
        has_rhos(study, "chains", c, &[rho], u)?;
    }
    Ok(())
}

impl Quantity {
    /// Its column name, as in results.csv.
    pub fn column(&self) -> &'static str {
        match self {
            Quantity::Energy => "E",
            Quantity::Bending => "E_be",
            Quantity::Adhesion => "E_ad",
            Quantity::WrappedFraction => "wrapped_fraction",
            Quantity::ContactAngle => "contact_angle_deg",
            Quantity::NeckRadius => "neck_radius",
            Quantity::Spacing => "L",
            Quantity::Force => "dE_dL",
            Quantity::EnergyPerParticle => "E_per_particle",
            Quantity::Multiplier => "spacing_multiplier",
        }
    }

    /// Its axis label in rich text, for a sweep of `scene`.
    pub fn label(&self, scene: SceneKind) -> String {
        let e = match scene {
            SceneKind::Single => "E_{1p}",
            SceneKind::Tube => "E_{tube}",
            SceneKind::Chain => "E_{np}",
        };
        match self {
            Quantity::Energy => format!("{e}/κ"),
            Quantity::Bending => "E_{be}/κ".into(),
            Quantity::Adhesion => "E_{ad}/κ".into(),
            Quantity::WrappedFraction => "wrapped fraction x".into(),
            Quantity::ContactAngle => "contact angle (°)".into(),
            Quantity::NeckRadius => "r_{neck}/R".into(),
            Quantity::Spacing => "L/R".into(),
            Quantity::Force => "dE/dL (κ/R)".into(),
            Quantity::EnergyPerParticle => "E_{np}/(nκ)".into(),
            Quantity::Multiplier => "multiplier of L's bound, dE/dL (κ/R)".into(),
        }
    }
}
