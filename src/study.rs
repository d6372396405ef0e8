//! Studies: sweeps over (ρ, u) with continuation, an optional error estimate from the
//! half-resolution grid, checkpoints that let an interrupted sweep resume, and the result
//! files (CSV tables, summary.json).
//!
//! A sweep is split into branches, one per ρ, each continuing in u in the order given:
//! the first state starts cold, every next one from the last state that converged. The
//! branches are independent and run in parallel. Every finished state is appended to
//! `checkpoint.jsonl` with what a continuation needs (grid and solution vector), so a rerun
//! skips what is done and continues from the same states: the results are those of a run
//! straight through.

use crate::config::{Config, GridKind, SceneKind};
use crate::error::Error;
use crate::observe::{DensitySample, Observables};
use crate::output::{Csv, num, write_atomic};
use crate::scene::chain::{ChainSpec, ChainStart, ChainState, solve_chain};
use crate::scene::single::{Grid, SingleSpec, SingleState, Start, solve_cold, solve_single};
use crate::scene::tube::{Spacing, TubeSpec, TubeStart, TubeState, solve_tube};
use crate::sqp::{ActiveKind, Settings};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// An extrapolated energy from the grid and its half-resolution grid (order 2).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ErrorEstimate {
    pub half_points: usize,
    pub half_energy: f64,
    /// Richardson: E + (E − E_half)/3.
    pub extrapolated: f64,
    /// Grid convergence index (Roache): 1.25 |E − E_half| / 3, a bound on |E − E∞|.
    pub error_bar: f64,
}

impl ErrorEstimate {
    pub fn new(points: usize, energy: f64, half_points: usize, half_energy: f64) -> Self {
        let r = points as f64 / half_points as f64;
        let denom = r * r - 1.0;
        Self {
            half_points,
            half_energy,
            extrapolated: energy + (energy - half_energy) / denom,
            error_bar: 1.25 * (energy - half_energy).abs() / denom,
        }
    }
}

/// An active constraint as reported.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Active {
    pub name: String,
    pub kind: String,
    pub multiplier: f64,
}

/// What a continuation needs to resume from a state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    pub grid: Grid,
    pub x: Vec<f64>,
    pub multipliers: Vec<f64>,
}

/// What a chain state adds to a record.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ChainRecord {
    pub particles: usize,
    /// E_np / n.
    pub energy_per_particle: f64,
    /// L_1 … L_(n−1).
    pub spacings: Vec<f64>,
    /// dE/dL_k where L_k is held (hard-sphere bound active, or pinned), else None.
    pub contact_forces: Vec<Option<f64>>,
    /// Each particle's wrapped fraction.
    pub wrapped_fractions: Vec<f64>,
    /// Narrowest radius between neighbours, then of the exit neck.
    pub necks: Vec<f64>,
    pub centres: Vec<f64>,
}

/// One solved state of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateRecord {
    pub rho: f64,
    pub u: f64,
    pub points: usize,
    pub status: String,
    pub message: String,
    pub energy: f64,
    pub bending: f64,
    pub adhesion: f64,
    pub wrapped_fraction: f64,
    pub contact_angle: Option<f64>,
    pub neck_radius: Option<f64>,
    pub charts: String,
    pub iterations: usize,
    pub time_s: f64,
    pub kkt: Option<f64>,
    pub active: Vec<Active>,
    /// Wrapping constraints that are active (the state sits on a limit of the model).
    pub wrapping_limits: Vec<String>,
    pub error: Option<ErrorEstimate>,
    /// Tube: the spacing L, dE/dL at an active hard-sphere bound, and the branch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_force: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch: Option<String>,
    /// Chain: spacings, contact forces and wrapped fractions of every particle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chain: Option<ChainRecord>,
    pub path: Vec<String>,
    pub profile: Vec<(f64, f64)>,
    pub densities: Vec<DensitySample>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<Checkpoint>,
}

impl StateRecord {
    pub fn converged(&self) -> bool {
        self.status == "converged"
    }

    fn from_state(spec: &SingleSpec, st: &SingleState, obs: &Observables, time_s: f64) -> Self {
        let sol = &st.solution;
        Self {
            bending: obs.bending,
            adhesion: obs.adhesion,
            wrapped_fraction: obs.wrapped_fraction.first().copied().unwrap_or(0.0),
            contact_angle: obs.contact_angle,
            neck_radius: obs.neck_radius,
            charts: st.layout().charts().into(),
            time_s,
            wrapping_limits: st.wrapping_limits(),
            path: st.path.clone(),
            profile: obs.profile.clone(),
            densities: obs.densities.clone(),
            checkpoint: Some(Checkpoint {
                grid: st.model.grid.clone(),
                x: sol.x.clone(),
                multipliers: sol.multipliers.clone(),
            }),
            ..Self::from_solution(spec.rho, spec.u, spec.points, sol)
        }
    }
}

/// The spec of one single-particle state from a config.
pub fn single_spec(cfg: &Config, rho: f64, u: f64, points: usize) -> SingleSpec {
    let mut spec = SingleSpec::new(rho, u, points);
    spec.graded = cfg.grid.kind == GridKind::Graded;
    if let Some(r) = cfg.scene.outer_radius {
        spec.outer_radius = r;
    }
    if let Some(r) = cfg.scene.neck_min {
        spec.neck_min = r;
    }
    spec
}

/// Solve one single-particle state (cold or continued), with the error estimate if asked.
pub fn solve_single_state(
    cfg: &Config,
    settings: &Settings,
    rho: f64,
    u: f64,
    prev: Option<&SingleState>,
) -> Result<(SingleState, StateRecord), String> {
    let spec = single_spec(cfg, rho, u, cfg.grid.points);
    let t = Instant::now();
    let st = match prev {
        Some(p) => {
            let s = solve_single(&spec, settings, Start::From(p))?;
            if s.converged() {
                s
            } else {
                solve_cold(&spec, settings)?
            }
        }
        None => solve_cold(&spec, settings)?,
    };
    let obs = st.observe();
    let mut rec = StateRecord::from_state(&spec, &st, &obs, t.elapsed().as_secs_f64());
    // (Skipped when the half grid would be below the scene's minimum.)
    if wants_estimate(
        cfg,
        st.converged(),
        spec.points,
        crate::config::MIN_POINTS_SINGLE,
    ) {
        let half = SingleSpec {
            points: spec.points / 2,
            ..spec.clone()
        };
        let hs = solve_single(&half, settings, Start::From(&st))?;
        rec.error = estimate(spec.points, &st.solution, half.points, &hs.solution);
    }
    explain_limits(&mut rec);
    rec.time_s = t.elapsed().as_secs_f64();
    Ok((st, rec))
}

/// How a config holds the spacings of a tube or chain: pinned, or free with or without the
/// hard-sphere bound.
fn spacing_of(cfg: &Config) -> Spacing {
    match cfg.scene.pin_spacing {
        Some(l) => Spacing::Pinned(l),
        None => Spacing::Free {
            hard_sphere: cfg.scene.hard_sphere,
        },
    }
}

/// The spec of one tube state from a config.
pub fn tube_spec(cfg: &Config, rho: f64, u: f64, points: usize) -> TubeSpec {
    let mut spec = TubeSpec::new(rho, u, points);
    spec.spacing = spacing_of(cfg);
    if let Some(r) = cfg.scene.neck_min {
        spec.neck_min = r;
    }
    spec
}

/// Solve one tube state (cold, or continued from the given states), with the error
/// estimate if asked.
pub fn solve_tube_state(
    cfg: &Config,
    settings: &Settings,
    rho: f64,
    u: f64,
    prevs: &[&TubeState],
) -> (TubeState, StateRecord) {
    let spec = tube_spec(cfg, rho, u, cfg.grid.points);
    let t = Instant::now();
    let st = if prevs.is_empty() {
        solve_tube(&spec, settings, TubeStart::Cold)
    } else {
        solve_tube(&spec, settings, TubeStart::From(prevs))
    };
    let obs = st.observe();
    let sol = &st.solution;
    let mut rec = StateRecord {
        bending: obs.bending,
        adhesion: obs.adhesion,
        wrapped_fraction: obs.wrapped_fraction,
        neck_radius: Some(obs.neck_radius),
        charts: "r(z)".into(),
        wrapping_limits: st.wrapping_limits(),
        spacing: Some(obs.spacing),
        contact_force: obs.contact_force,
        branch: Some(format!("{:?}", st.branch).to_lowercase()),
        path: st.path.clone(),
        profile: obs.profile,
        densities: obs.densities,
        ..StateRecord::from_solution(rho, u, spec.points, &st.solution)
    };
    if wants_estimate(cfg, st.converged(), spec.points, crate::config::MIN_POINTS) {
        let half = TubeSpec {
            points: spec.points / 2,
            ..spec.clone()
        };
        let hs = solve_tube(&half, settings, TubeStart::From(&[&st]));
        rec.error = estimate(spec.points, sol, half.points, &hs.solution);
    }
    explain_limits(&mut rec);
    rec.time_s = t.elapsed().as_secs_f64();
    (st, rec)
}

/// The spec of one chain state from a config.
pub fn chain_spec(cfg: &Config, rho: f64, u: f64, points: usize) -> ChainSpec {
    let mut spec = ChainSpec::new(rho, u, cfg.scene.particles.unwrap_or(2), points);
    spec.spacing = spacing_of(cfg);
    if let Some(r) = cfg.scene.outer_radius {
        spec.outer_radius = r;
    }
    if let Some(r) = cfg.scene.neck_min {
        spec.neck_min = r;
    }
    spec
}

/// The record of a chain state.
pub fn chain_record(spec: &ChainSpec, st: &ChainState, time_s: f64) -> StateRecord {
    let obs = st.observe();
    let sol = &st.solution;
    StateRecord {
        bending: obs.bending,
        adhesion: obs.adhesion,
        wrapped_fraction: obs.wrapped_fraction.first().copied().unwrap_or(f64::NAN),
        contact_angle: obs.contact_angle,
        neck_radius: obs.necks.first().copied(),
        charts: st.model.grid.layout.charts().into(),
        time_s,
        wrapping_limits: st.wrapping_limits(),
        chain: Some(ChainRecord {
            particles: spec.particles,
            energy_per_particle: obs.energy_per_particle,
            spacings: obs.spacings,
            contact_forces: obs.contact_forces,
            wrapped_fractions: obs.wrapped_fraction,
            necks: obs.necks,
            centres: obs.centres,
        }),
        path: st.path.clone(),
        profile: obs.profile,
        densities: obs.densities,
        checkpoint: Some(Checkpoint {
            grid: st.model.grid.clone(),
            x: sol.x.clone(),
            multipliers: sol.multipliers.clone(),
        }),
        ..StateRecord::from_solution(spec.rho, spec.u, spec.points, sol)
    }
}

/// Solve one chain state (cold or continued), with the error estimate if asked.
pub fn solve_chain_state(
    cfg: &Config,
    settings: &Settings,
    rho: f64,
    u: f64,
    prev: Option<&ChainState>,
) -> Result<(ChainState, StateRecord), String> {
    let spec = chain_spec(cfg, rho, u, cfg.grid.points);
    let t = Instant::now();
    let st = match prev {
        Some(p) => solve_chain(&spec, settings, ChainStart::From(p))?,
        None => solve_chain(&spec, settings, ChainStart::Cold)?,
    };
    let mut rec = chain_record(&spec, &st, 0.0);
    let min = crate::config::MIN_POINTS_SINGLE * spec.particles;
    if wants_estimate(cfg, st.converged(), spec.points, min) {
        let half = ChainSpec {
            points: spec.points / 2,
            ..spec.clone()
        };
        let hs = solve_chain(&half, settings, ChainStart::From(&st))?;
        rec.error = estimate(spec.points, &st.solution, half.points, &hs.solution);
    }
    explain_limits(&mut rec);
    rec.time_s = t.elapsed().as_secs_f64();
    Ok((st, rec))
}

/// Say in the message of a state on a wrapping limit what that means and what to try.
fn explain_limits(rec: &mut StateRecord) {
    if rec.wrapping_limits.is_empty() {
        return;
    }
    let n = rec.wrapping_limits.len();
    let first = rec.wrapping_limits[..n.min(3)].join(", ");
    rec.message = format!(
        "{}; on {n} wrapping limit(s) ({first}{}): no physical state (open necks, no fold-back) \
         was found at this (ρ, u) — at large u and ρ the necks close and the free membrane \
         collapses onto the wrapped particle (model.md, Pitfalls); lower u, or sweep u upwards \
         from a physical state to find where the physical branch ends",
        rec.message,
        if n > 3 { ", …" } else { "" }
    );
}

/// Whether to solve the half grid too: asked for, the state converged, and the half grid
/// not below the scene's minimum.
fn wants_estimate(cfg: &Config, converged: bool, points: usize, min_points: usize) -> bool {
    cfg.output.error_estimate && converged && points / 2 >= min_points
}

/// The error estimate from a state and its half-grid solve (None if that did not converge).
fn estimate(
    points: usize,
    fine: &crate::sqp::Solution,
    half_points: usize,
    half: &crate::sqp::Solution,
) -> Option<ErrorEstimate> {
    half.converged()
        .then(|| ErrorEstimate::new(points, fine.objective, half_points, half.objective))
}

fn active_list(sol: &crate::sqp::Solution) -> Vec<Active> {
    sol.active
        .iter()
        .map(|a| Active {
            name: a.name.clone(),
            kind: match a.kind {
                ActiveKind::Inequality => "inequality",
                ActiveKind::LowerBound => "lower_bound",
                ActiveKind::UpperBound => "upper_bound",
            }
            .into(),
            multiplier: a.multiplier,
        })
        .collect()
}

/// Where a study writes and how it reports progress.
pub struct RunOptions {
    pub out: PathBuf,
    pub progress: bool,
}

/// One part of a sweep split for a cluster's job array: shard `index` (from 1) of `count`.
/// Branch k of the sweep (the k-th ρ, from 0) belongs to shard k mod count + 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    fn takes(&self, branch: usize) -> bool {
        branch % self.count == self.index - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not I/N with 1 ≤ I ≤ N (for example 2/8)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Key of a state in a sweep.
fn key(rho: f64, u: f64) -> (u64, u64) {
    (rho.to_bits(), u.to_bits())
}

/// Append one finished state to the checkpoint (one JSON line, flushed at once; a line cut
/// short by a kill is skipped when read back).
fn append_checkpoint(ckpt: &Mutex<std::fs::File>, rec: &StateRecord) {
    if let Ok(line) = serde_json::to_string(rec) {
        let mut f = ckpt.lock().unwrap_or_else(|e| e.into_inner());
        let _ = writeln!(f, "{line}");
        let _ = f.flush();
    }
}

/// Read a checkpoint file (ignoring a partly written last line).
fn read_checkpoint(path: &Path) -> HashMap<(u64, u64), StateRecord> {
    let mut map = HashMap::new();
    if let Ok(f) = std::fs::File::open(path) {
        for line in std::io::BufReader::new(f).lines().map_while(Result::ok) {
            if let Ok(r) = serde_json::from_str::<StateRecord>(&line) {
                map.insert(key(r.rho, r.u), r);
            }
        }
    }
    map
}

/// Run the sweep a config describes; returns the records in (ρ, u) order of the config.
pub fn run(cfg: &Config, opts: &RunOptions) -> Result<Vec<StateRecord>, Error> {
    run_shard(cfg, opts, None)
}

/// Run the branches of a sweep that belong to `shard` (all without one).
pub fn run_shard(
    cfg: &Config,
    opts: &RunOptions,
    shard: Option<Shard>,
) -> Result<Vec<StateRecord>, Error> {
    let io = |what: &str, p: &Path| {
        let what = format!("{what} {}", p.display());
        move |e| Error::io(what, e)
    };
    std::fs::create_dir_all(&opts.out).map_err(io("cannot create", &opts.out))?;
    let ckpt_path = opts.out.join("checkpoint.jsonl");
    let done = read_checkpoint(&ckpt_path);
    let ckpt = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&ckpt_path)
            .map_err(io("cannot open", &ckpt_path))?,
    );
    let rhos: Vec<f64> = cfg
        .model
        .rho
        .values()
        .into_iter()
        .enumerate()
        .filter(|&(k, _)| shard.is_none_or(|s| s.takes(k)))
        .map(|(_, r)| r)
        .collect();
    let us = cfg.model.u.values();
    let total = (rhos.len() * us.len()) as u64;
    let bar = progress_bar(total, opts.progress);
    let start = Instant::now();
    let branches: Vec<Vec<StateRecord>> = rhos
        .par_iter()
        .map(|&rho| {
            let branch = Branch {
                cfg,
                rho,
                us: &us,
                done: &done,
                ckpt: &ckpt,
                bar: &bar,
            };
            match cfg.scene.kind {
                SceneKind::Tube => tube_branch(cfg, rho, &us, &done, &ckpt, &bar),
                SceneKind::Chain => branch.continue_in_u(
                    |u, prev: Option<&ChainState>| {
                        solve_chain_state(cfg, &cfg.solver, rho, u, prev).map(|(_, r)| r)
                    },
                    |u, c| {
                        let spec = chain_spec(cfg, rho, u, cfg.grid.points);
                        ChainState::restore(&spec, &c.grid, c.x.clone(), c.multipliers.clone())
                    },
                ),
                SceneKind::Single => branch.continue_in_u(
                    |u, prev: Option<&SingleState>| {
                        solve_single_state(cfg, &cfg.solver, rho, u, prev).map(|(_, r)| r)
                    },
                    |u, c| {
                        let spec = single_spec(cfg, rho, u, cfg.grid.points);
                        SingleState::restore(&spec, &c.grid, c.x.clone(), c.multipliers.clone())
                    },
                ),
            }
        })
        .collect();
    bar.finish_and_clear();
    let records: Vec<StateRecord> = branches.into_iter().flatten().collect();
    write_results(
        cfg,
        &opts.out,
        &records,
        start.elapsed().as_secs_f64(),
        shard,
    )?;
    Ok(records)
}

/// What `merge` reads from a shard's summary.json.
#[derive(Deserialize)]
struct ShardSummary {
    config: Config,
    shard: Option<Shard>,
    wall_time_s: f64,
}

/// Join the results of a sweep's shards (their output directories) into `out`: the tables,
/// summary and checkpoint one machine running the whole sweep would have written (the
/// summary's wall time is the shards' sum).
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<Vec<StateRecord>, Error> {
    let bad = |msg: String| Error::Unavailable(format!("merge: {msg}"));
    let mut cfg: Option<Config> = None;
    let mut seen: Vec<Shard> = Vec::new();
    let mut wall = 0.0;
    let mut done: HashMap<(u64, u64), StateRecord> = HashMap::new();
    for dir in shards {
        let p = dir.join("summary.json");
        let text = std::fs::read_to_string(&p)
            .map_err(|e| Error::io(format!("cannot read {}", p.display()), e))?;
        let sum: ShardSummary = serde_json::from_str(&text)
            .map_err(|e| bad(format!("{} is not a tubewrap summary: {e}", p.display())))?;
        let Some(sh) = sum.shard else {
            return Err(bad(format!(
                "{} is a whole sweep, not a shard (run with --shard I/N)",
                dir.display()
            )));
        };
        match &cfg {
            None => cfg = Some(sum.config),
            Some(c) if *c != sum.config => {
                return Err(bad(format!(
                    "{} ran another config than {}",
                    dir.display(),
                    shards[0].display()
                )));
            }
            _ => {}
        }
        if seen.iter().any(|s| s.count != sh.count) {
            return Err(bad(format!(
                "shard {sh} does not split the sweep like the others"
            )));
        }
        if seen.contains(&sh) {
            return Err(bad(format!("shard {sh} given twice")));
        }
        seen.push(sh);
        wall += sum.wall_time_s;
        done.extend(read_checkpoint(&dir.join("checkpoint.jsonl")));
    }
    let cfg = cfg.ok_or_else(|| bad("no shard directories given".into()))?;
    let count = seen[0].count;
    if let Some(i) = (1..=count).find(|&i| !seen.iter().any(|s| s.index == i)) {
        return Err(bad(format!("shard {i}/{count} is missing")));
    }
    let mut records = Vec::new();
    let rhos = cfg.model.rho.values();
    for (k, &rho) in rhos.iter().enumerate() {
        for u in cfg.model.u.values() {
            let rec = done.get(&key(rho, u)).ok_or_else(|| {
                bad(format!(
                    "the state ρ = {rho}, u = {u} is not in shard {}/{count}'s checkpoint: \
                     rerun that shard (it resumes from what it wrote)",
                    k % count + 1
                ))
            })?;
            records.push(rec.clone());
        }
    }
    std::fs::create_dir_all(out)
        .map_err(|e| Error::io(format!("cannot create {}", out.display()), e))?;
    let mut lines = String::new();
    for r in &records {
        if let Ok(l) = serde_json::to_string(r) {
            lines.push_str(&l);
            lines.push('\n');
        }
    }
    let ck = out.join("checkpoint.jsonl");
    write_atomic(&ck, lines.as_bytes())
        .map_err(|e| Error::io(format!("cannot write {}", ck.display()), e))?;
    write_results(&cfg, out, &records, wall, None)?;
    Ok(records)
}

/// One ρ of a sweep and what it writes to.
struct Branch<'a> {
    cfg: &'a Config,
    rho: f64,
    us: &'a [f64],
    done: &'a HashMap<(u64, u64), StateRecord>,
    ckpt: &'a Mutex<std::fs::File>,
    bar: &'a indicatif::ProgressBar,
}

impl Branch<'_> {
    /// Continue in u in the order given, each state from the last converged one (restored
    /// from its checkpoint record, so a resumed sweep continues from the same states).
    fn continue_in_u<S>(
        &self,
        solve: impl Fn(f64, Option<&S>) -> Result<StateRecord, String>,
        restore: impl Fn(f64, &Checkpoint) -> Option<S>,
    ) -> Vec<StateRecord> {
        let rho = self.rho;
        let mut out = Vec::new();
        let mut prev: Option<S> = None;
        for &u in self.us {
            let rec = match self.done.get(&key(rho, u)) {
                Some(r) => r.clone(),
                None => {
                    let rec = solve(u, prev.as_ref())
                        .unwrap_or_else(|msg| failed_record(rho, u, self.cfg.grid.points, msg));
                    append_checkpoint(self.ckpt, &rec);
                    rec
                }
            };
            if rec.converged()
                && let Some(s) = rec.checkpoint.as_ref().and_then(|c| restore(u, c))
            {
                prev = Some(s);
            }
            self.bar.inc(1);
            self.bar.set_message(format!(
                "ρ = {rho}, u = {u}: {} E = {:.6}",
                rec.status, rec.energy
            ));
            out.push(rec);
        }
        out
    }
}

/// One ρ of a tube sweep: continued upwards and downwards in u (the tube has two branches
/// and a one-way sweep can stay on the higher one, model.md), keeping at each u the better
/// state. A branch whose states are all in the checkpoint is read back; otherwise it is
/// recomputed whole (deterministically, so the results are those of a straight run).
fn tube_branch(
    cfg: &Config,
    rho: f64,
    us: &[f64],
    done: &HashMap<(u64, u64), StateRecord>,
    ckpt: &Mutex<std::fs::File>,
    bar: &indicatif::ProgressBar,
) -> Vec<StateRecord> {
    if us.iter().all(|&u| done.contains_key(&key(rho, u))) {
        bar.inc(us.len() as u64);
        return us.iter().map(|&u| done[&key(rho, u)].clone()).collect();
    }
    let pass = |order: Vec<usize>| {
        let mut out: Vec<Option<(TubeState, StateRecord)>> = (0..us.len()).map(|_| None).collect();
        let mut prev: Option<usize> = None;
        for k in order {
            let from: Vec<&TubeState> = prev
                .and_then(|p| out[p].as_ref())
                .map(|(s, _)| s)
                .into_iter()
                .collect();
            let (st, rec) = solve_tube_state(cfg, &cfg.solver, rho, us[k], &from);
            let ok = st.converged();
            out[k] = Some((st, rec));
            if ok {
                prev = Some(k);
            }
        }
        out
    };
    let up = pass((0..us.len()).collect());
    let down = pass((0..us.len()).rev().collect());
    let mut recs = Vec::new();
    for (a, b) in up.into_iter().zip(down) {
        let (sa, mut ra) = a.expect("every u solved");
        let (sb, mut rb) = b.expect("every u solved");
        let (sa_phys, sb_phys) = (sa.is_physical(), sb.is_physical());
        let pick_a = match (sa_phys, sb_phys) {
            (true, false) => true,
            (false, true) => false,
            _ => !(sb.converged() && (!sa.converged() || rb.energy < ra.energy)),
        };
        let rec = if pick_a {
            ra.path.insert(0, "upward sweep".into());
            ra
        } else {
            rb.path.insert(0, "downward sweep".into());
            rb
        };
        append_checkpoint(ckpt, &rec);
        bar.inc(1);
        recs.push(rec);
    }
    recs
}

fn failed_record(rho: f64, u: f64, points: usize, msg: String) -> StateRecord {
    StateRecord {
        rho,
        u,
        points,
        status: "failed".into(),
        message: msg,
        ..StateRecord::blank()
    }
}

impl StateRecord {
    /// A record with no state in it (NaN energies, nothing active), for struct updates.
    fn blank() -> Self {
        Self {
            rho: f64::NAN,
            u: f64::NAN,
            points: 0,
            status: String::new(),
            message: String::new(),
            energy: f64::NAN,
            bending: f64::NAN,
            adhesion: f64::NAN,
            wrapped_fraction: f64::NAN,
            contact_angle: None,
            neck_radius: None,
            charts: String::new(),
            iterations: 0,
            time_s: 0.0,
            kkt: None,
            active: Vec::new(),
            wrapping_limits: Vec::new(),
            error: None,
            spacing: None,
            contact_force: None,
            branch: None,
            chain: None,
            path: Vec::new(),
            profile: Vec::new(),
            densities: Vec::new(),
            checkpoint: None,
        }
    }

    /// The fields every scene fills the same way from a solution.
    fn from_solution(rho: f64, u: f64, points: usize, sol: &crate::sqp::Solution) -> Self {
        Self {
            rho,
            u,
            points,
            status: sol.status.to_string(),
            message: sol.message.clone(),
            energy: sol.objective,
            iterations: sol.iterations,
            kkt: sol.kkt.map(|k| k.max()),
            active: active_list(sol),
            ..Self::blank()
        }
    }
}

fn progress_bar(total: u64, show: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !show || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} states, eta {eta}  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// How a study was run, next to its numbers.
#[derive(Serialize)]
struct Summary<'a> {
    tubewrap_version: &'static str,
    scene: String,
    config: &'a Config,
    points: usize,
    grid: GridKind,
    tolerance: f64,
    /// Set when this is one shard of a sweep (`tubewrap merge` joins them).
    #[serde(skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
    states: usize,
    converged: usize,
    wall_time_s: f64,
    per_state: Vec<StateSummary<'a>>,
}

#[derive(Serialize)]
struct StateSummary<'a> {
    rho: f64,
    u: f64,
    status: &'a str,
    message: &'a str,
    energy: f64,
    error: Option<&'a ErrorEstimate>,
    charts: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    spacing: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    contact_force: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    branch: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    chain: Option<&'a ChainRecord>,
    iterations: usize,
    time_s: f64,
    kkt: Option<f64>,
    active: &'a [Active],
    wrapping_limits: &'a [String],
    path: &'a [String],
}

fn chain_column(r: &StateRecord, f: impl Fn(&ChainRecord) -> String) -> String {
    r.chain.as_ref().map(f).unwrap_or_default()
}

/// Values separated by spaces (one CSV cell); a missing value is written as `-`.
fn join(v: impl Iterator<Item = Option<f64>>) -> String {
    v.map(|x| x.map_or("-".to_string(), |x| num(Some(x))))
        .collect::<Vec<_>>()
        .join(" ")
}

/// results.csv, profiles.csv, densities.csv and summary.json.
pub fn write_results(
    cfg: &Config,
    out: &Path,
    records: &[StateRecord],
    wall: f64,
    shard: Option<Shard>,
) -> Result<(), Error> {
    let mut t = Csv::new(&[
        "rho",
        "u",
        "points",
        "status",
        "energy",
        "bending",
        "adhesion",
        "wrapped_fraction",
        "contact_angle_deg",
        "neck_radius",
        "charts",
        "energy_extrapolated",
        "energy_error_bar",
        "iterations",
        "time_s",
        "wrapping_limits",
        "spacing",
        "dE_dL_at_held_L",
        "branch",
        "particles",
        "energy_per_particle",
        "spacings",
        "dE_dL_k",
        "wrapped_fractions",
    ]);
    let mut prof = Csv::new(&["rho", "u", "r", "z"]);
    let mut dens = Csv::new(&["rho", "u", "z", "e_be", "e_ad", "e"]);
    for r in records {
        t.row(&[
            r.rho.to_string(),
            r.u.to_string(),
            r.points.to_string(),
            r.status.clone(),
            num(Some(r.energy)),
            num(Some(r.bending)),
            num(Some(r.adhesion)),
            num(Some(r.wrapped_fraction)),
            num(r.contact_angle),
            num(r.neck_radius),
            r.charts.clone(),
            num(r.error.as_ref().map(|e| e.extrapolated)),
            num(r.error.as_ref().map(|e| e.error_bar)),
            r.iterations.to_string(),
            format!("{:.4}", r.time_s),
            r.wrapping_limits.join(" "),
            num(r.spacing),
            num(r.contact_force),
            r.branch.clone().unwrap_or_default(),
            chain_column(r, |c| c.particles.to_string()),
            chain_column(r, |c| num(Some(c.energy_per_particle))),
            chain_column(r, |c| join(c.spacings.iter().map(|&l| Some(l)))),
            chain_column(r, |c| join(c.contact_forces.iter().copied())),
            chain_column(r, |c| join(c.wrapped_fractions.iter().map(|&w| Some(w)))),
        ]);
        for &(x, z) in &r.profile {
            prof.row(&[
                r.rho.to_string(),
                r.u.to_string(),
                num(Some(x)),
                num(Some(z)),
            ]);
        }
        for d in &r.densities {
            dens.row(&[
                r.rho.to_string(),
                r.u.to_string(),
                num(Some(d.z)),
                num(Some(d.e_be)),
                num(Some(d.e_ad)),
                num(Some(d.e)),
            ]);
        }
    }
    let w = |csv: &Csv, name: &str| {
        let p = out.join(name);
        csv.write(&p)
            .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))
    };
    w(&t, "results.csv")?;
    w(&prof, "profiles.csv")?;
    w(&dens, "densities.csv")?;
    let summary = Summary {
        tubewrap_version: env!("CARGO_PKG_VERSION"),
        scene: cfg.scene.kind.to_string(),
        config: cfg,
        points: cfg.grid.points,
        grid: cfg.grid.kind,
        tolerance: cfg.solver.tol,
        shard,
        states: records.len(),
        converged: records.iter().filter(|r| r.converged()).count(),
        wall_time_s: wall,
        per_state: records
            .iter()
            .map(|r| StateSummary {
                rho: r.rho,
                u: r.u,
                status: &r.status,
                message: &r.message,
                energy: r.energy,
                error: r.error.as_ref(),
                charts: &r.charts,
                spacing: r.spacing,
                contact_force: r.contact_force,
                branch: r.branch.as_deref(),
                chain: r.chain.as_ref(),
                iterations: r.iterations,
                time_s: r.time_s,
                kkt: r.kkt,
                active: &r.active,
                wrapping_limits: &r.wrapping_limits,
                path: &r.path,
            })
            .collect(),
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::io("cannot serialise the summary", std::io::Error::other(e)))?;
    let p = out.join("summary.json");
    write_atomic(&p, json.as_bytes())
        .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))?;
    Ok(())
}
