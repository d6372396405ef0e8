//! One branch of a sweep: a fixed ρ, continued in u as the scene's [`Sweep`] says, each
//! state solved with [`solve_state`] and appended to the checkpoint.

use super::checkpoint::{self, Key};
use super::identity::Identity;
use super::record::StateRecord;
use super::{Reach, solve_state};
use crate::config::Config;
use crate::scene::drive::prefers;
use crate::scene::{BranchEnd, Scene, Spec, State, Sweep};
use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One ρ of a sweep and what it writes to.
pub(crate) struct Branch<'a> {
    pub cfg: &'a Config,
    pub identity: &'a Identity,
    pub fingerprint: &'a str,
    pub rho: f64,
    pub us: &'a [f64],
    /// The checkpoint's states computed under this run's identity.
    pub done: &'a HashMap<Key, StateRecord>,
    pub ckpt: &'a Mutex<std::fs::File>,
    pub bar: &'a indicatif::ProgressBar,
    /// States taken from the checkpoint, over all branches.
    pub reused: &'a AtomicUsize,
}

impl Branch<'_> {
    pub fn run<S: Scene>(&self) -> Vec<StateRecord> {
        match S::sweep(&S::options(self.cfg)) {
            Sweep::OneWay => self.one_way::<S>(),
            Sweep::BothWays => self.both_ways::<S>(),
        }
    }

    fn spec<S: Scene>(&self, u: f64) -> Spec<S::Options> {
        Spec::with_options(self.rho, u, self.cfg.grid.points, S::options(self.cfg))
    }

    /// A state solved (cold, or from `prev`), its record marked failed if no start could
    /// be solved.
    fn solve<S: Scene>(
        &self,
        u: f64,
        prev: Option<&State<S>>,
        reach: Reach,
    ) -> (Option<State<S>>, StateRecord) {
        match solve_state::<S>(self.cfg, self.fingerprint, &self.spec::<S>(u), prev, reach) {
            Ok((st, rec)) => (Some(st), rec),
            Err(e) => {
                let (points, msg) = (self.cfg.grid.points, e.to_string());
                let mut rec = StateRecord::failed(self.rho, u, points, msg, self.fingerprint);
                rec.sigma = self.cfg.model.sigma();
                rec.aspect = self.cfg.model.particle().aspect;
                (None, rec)
            }
        }
    }

    /// The enveloped record at u, past the end of the branch found below it.
    fn past_end<S: Scene>(&self, u: f64, end: BranchEnd) -> StateRecord {
        let mut rec = StateRecord::past_end::<S>(&self.spec::<S>(u), end, self.fingerprint);
        super::exact_error(self.cfg, &mut rec);
        rec
    }

    fn report(&self, rec: &StateRecord) {
        self.bar.inc(1);
        self.bar.set_message(format!(
            "ρ = {}, u = {}: {}{}",
            rec.rho,
            rec.u,
            rec.status,
            rec.energy()
                .map(|e| format!(" E = {e:.6}"))
                .unwrap_or_default()
        ));
    }

    /// Continue in u in the order given, each state from the last converged one (restored
    /// from its checkpoint record, so a resumed sweep continues from the same states).
    fn one_way<S: Scene>(&self) -> Vec<StateRecord> {
        let mut out = Vec::new();
        let mut prev: Option<State<S>> = None;
        let mut end: Option<BranchEnd> = None;
        for &u in self.us {
            let rec = match self.done.get(&checkpoint::key(self.rho, u)) {
                Some(r) => {
                    self.reused.fetch_add(1, Ordering::Relaxed);
                    r.clone()
                }
                None => {
                    let rec = match end.filter(|e| e.above <= u) {
                        Some(e) => self.past_end::<S>(u, e),
                        None => self.solve(u, prev.as_ref(), Reach::Search).1,
                    };
                    checkpoint::append(self.ckpt, self.identity, &rec);
                    rec
                }
            };
            end = rec.branch_end.or(end);
            if rec.is_result()
                && let Some(s) = rec
                    .checkpoint
                    .as_ref()
                    .and_then(|c| State::restore(&self.spec::<S>(u), c))
            {
                prev = Some(s);
            }
            self.report(&rec);
            out.push(rec);
        }
        out
    }

    /// One pass over the u in `order`, each state from the last converged one, reached as
    /// `reach` says.
    fn pass<S: Scene>(
        &self,
        order: impl Iterator<Item = usize>,
        reach: Reach,
    ) -> Vec<(Option<State<S>>, StateRecord)> {
        let mut out: Vec<Option<(Option<State<S>>, StateRecord)>> =
            (0..self.us.len()).map(|_| None).collect();
        let mut prev: Option<usize> = None;
        let mut end: Option<BranchEnd> = None;
        for k in order {
            let from = prev
                .and_then(|p| out[p].as_ref())
                .and_then(|(s, _)| s.as_ref());
            let u = self.us[k];
            let (st, rec) = match end.filter(|e| e.above <= u) {
                Some(e) => (None, self.past_end::<S>(u, e)),
                None => self.solve(u, from, reach),
            };
            end = rec.branch_end.or(end);
            let ok = st.as_ref().is_some_and(State::converged);
            out[k] = Some((st, rec));
            if ok {
                prev = Some(k);
            }
        }
        out.into_iter()
            .map(|o| o.expect("every u solved"))
            .collect()
    }

    /// Search every point upwards (continuing from each state too), continue downwards, and
    /// keep at each u the better state, every state found listed. A branch
    /// whose states are all in the checkpoint is read back; otherwise it is recomputed
    /// whole (deterministically, so the results are those of a straight run).
    fn both_ways<S: Scene>(&self) -> Vec<StateRecord> {
        let keys: Vec<Key> = self
            .us
            .iter()
            .map(|&u| checkpoint::key(self.rho, u))
            .collect();
        if keys.iter().all(|k| self.done.contains_key(k)) {
            self.bar.inc(self.us.len() as u64);
            self.reused.fetch_add(keys.len(), Ordering::Relaxed);
            return keys.iter().map(|k| self.done[k].clone()).collect();
        }
        // (The passes share nothing until compared: each on its own thread where one is free.)
        let (up, down) = rayon::join(
            || self.pass::<S>(0..self.us.len(), Reach::Search),
            || self.pass::<S>((0..self.us.len()).rev(), Reach::Continue),
        );
        let mut recs = Vec::new();
        for ((sa, mut ra), (sb, mut rb)) in up.into_iter().zip(down) {
            // (The searched pass's state where both reached the same one: its answer is the
            // point's own, not its path's.)
            let first = match (ra.energy(), rb.energy(), &sa, &sb) {
                (Some(_), Some(_), _, _) if ra.same_answer(&rb) => true,
                (Some(a), Some(b), _, _) => a <= b,
                (Some(_), None, _, _) => true,
                (None, Some(_), _, _) => false,
                (None, None, Some(a), Some(b)) => prefers(a, b),
                (None, None, a, _) => a.is_some(),
            };
            let rec = if first {
                ra.path.insert(0, "upward sweep".into());
                ra.merge_branches(&rb);
                ra
            } else {
                rb.path.insert(0, "downward sweep".into());
                rb.merge_branches(&ra);
                rb
            };
            checkpoint::append(self.ckpt, self.identity, &rec);
            self.report(&rec);
            recs.push(rec);
        }
        recs
    }
}
