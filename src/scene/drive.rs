//! How any [`Scene`] is solved: a start solved with grid refits, the better of two states,
//! warm continuation steps (split into sub-steps where a step leaves the physical branch),
//! cold solves (nested iteration from a coarse grid, every candidate start, and a
//! continuation from an easy state when none is physical), and the continuation a sweep
//! takes from a neighbouring state.

use super::follow::{BRACKET, FollowSettings, follow};
use super::{BranchEnd, Fit, Scene, SceneError, Spec, Start, State};
use crate::sqp::{Settings, Sqp};

/// Most re-fits of a grid after the first solve.
pub const MAX_REFITS: usize = 3;

/// Solve a start, re-fitting the grid to the solution while it moves (the scene's
/// [`Scene::refit`]), so that a state's grid is a function of the state, not of the start.
/// A start solved a moment ago on this thread under the same settings is not solved again
/// ([`super::memo`]): a point's search meets the same start more than once.
pub fn solve<S: Scene>(settings: &Settings, start: Start<S>) -> Result<State<S>, SceneError> {
    let key = super::memo::Key::of(settings, &start);
    if let Some(st) = super::memo::recall(&key) {
        return Ok(st);
    }
    let st = solve_anew(settings, start)?;
    super::memo::keep(key, &st);
    Ok(st)
}

/// Most SQP iterations of a re-solve on a refitted grid. It starts from a converged shape
/// moved onto the new grid (fig5: at most 14 measured), so one that needs more met a
/// transfer it cannot use: at ρ = 0.1, m̃ = 0.25, u = 2.25 (500 points) such a re-solve ran
/// its 200 iterations without converging, half of the point's time, and lost the state it
/// came from.
pub const REFIT_ITERATIONS: usize = 40;

/// [`solve`] without the memo: the start solved, then re-solved on the grid refitted to its
/// solution while that moves; a re-solve that fails or does not converge leaves the state
/// on the grid it converged on.
fn solve_anew<S: Scene>(settings: &Settings, start: Start<S>) -> Result<State<S>, SceneError> {
    let sqp = Sqp::new(settings.clone());
    let solution = sqp.solve_warm(&start.model.nlp, &start.x0, start.multipliers.as_deref())?;
    let path = vec![
        start.label,
        format!(
            "solve: {} in {} iterations",
            solution.status, solution.iterations
        ),
    ];
    let mut st = State {
        model: start.model,
        solution,
        path,
        branch_end: None,
    };
    let resolve = Sqp::new(settings.capped(REFIT_ITERATIONS));
    for _ in 0..MAX_REFITS {
        if !st.solution.converged() {
            break;
        }
        let Some(next) = S::refit(&st.model, &st.solution, Fit::Moved) else {
            break;
        };
        st.path.push(next.label);
        match resolve.solve_warm(&next.model.nlp, &next.x0, None) {
            Ok(solution) if solution.converged() => {
                st.path.push(format!(
                    "re-solve on the refitted grid: {} in {} iterations",
                    solution.status, solution.iterations
                ));
                (st.model, st.solution) = (next.model, solution);
            }
            Ok(solution) => {
                st.path.push(format!(
                    "the re-solve did not converge ({} in {} iterations): the state stays on \
                     the grid it converged on",
                    solution.status, solution.iterations
                ));
                break;
            }
            Err(e) => {
                st.path.push(format!(
                    "the re-solve could not start ({e}): the state stays on the grid it \
                     converged on"
                ));
                break;
            }
        }
    }
    Ok(st)
}

/// A physical state re-solved on the grid fitted to it exactly ([`Fit::Exact`]) until that
/// grid stays (at most [`MAX_REFITS`] times): a point's answer then sits on the grid its own
/// state fits, not on one its path left within [`super::profile::REFIT_SPLIT`] (3e-5 in E
/// measured between a sweep's state and a cold one at ρ = 0.1, u = 2.2). A re-solve that
/// does not stay physical leaves the state as it was, and so does a branch's last state
/// below its end (a state of another u: the evidence of envelopment, not an answer). Each
/// re-solve is capped at [`REFIT_ITERATIONS`], as a refit in [`solve`] is.
pub fn settle<S: Scene>(settings: &Settings, mut st: State<S>) -> State<S> {
    for _ in 0..MAX_REFITS {
        if !st.is_physical() || st.branch_end.is_some() {
            break;
        }
        let Some(start) = S::refit(&st.model, &st.solution, Fit::Exact) else {
            break;
        };
        match solve(&settings.capped(REFIT_ITERATIONS), start) {
            Ok(mut next) if next.is_physical() => {
                let mut path = std::mem::take(&mut st.path);
                path.push("settled on the grid its state fits".into());
                path.append(&mut next.path);
                next.path = path;
                st = next;
            }
            _ => break,
        }
    }
    st
}

/// Whether `a` is at least as good as `b`: physical first, then converged, then the lower
/// energy.
pub fn prefers<S: Scene>(a: &State<S>, b: &State<S>) -> bool {
    match a.verdict().rank().cmp(&b.verdict().rank()) {
        std::cmp::Ordering::Less => true,
        std::cmp::Ordering::Greater => false,
        _ => a.solution.objective <= b.solution.objective,
    }
}

/// The better of two states of one (ρ, u) (see [`prefers`]).
pub fn better<S: Scene>(a: State<S>, b: State<S>) -> State<S> {
    if prefers(&a, &b) { a } else { b }
}

/// A warm start from a neighbouring state: on its grid with its solution and multipliers
/// when the grid fits, else from its shape on a grid fitted to it.
pub fn warm<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
) -> Result<State<S>, SceneError> {
    let start = if S::same_grid(&prev.model.spec, spec) {
        Start {
            label: "warm start".into(),
            model: S::build(spec, &prev.model.grid),
            x0: prev.solution.x.clone(),
            multipliers: Some(prev.solution.multipliers.clone()),
        }
    } else {
        S::start_like(spec, prev)?
    };
    solve(settings, start)
}

/// Continue from `prev` to `spec` in `n` equal steps of (ρ, u); None if a step fails, or
/// if `prev` is at `spec`'s (ρ, u) already (a state refined onto a finer grid at its own
/// point: each sub-step would be the step itself, and then the state re-solved from itself,
/// three solves and refits for nothing, 1.2 s of 3.4 at ρ = 0.05, σ̃ = 0.5, u = 8 on 1000
/// points).
pub fn substeps<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
    n: usize,
) -> Option<State<S>> {
    let (u0, r0) = (prev.model.spec.u, prev.model.spec.rho);
    if (u0, r0) == (spec.u, spec.rho) {
        return None;
    }
    let mut cur: Option<State<S>> = None;
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let s = spec.at(r0 + t * (spec.rho - r0), u0 + t * (spec.u - u0));
        let next = warm(&s, settings, cur.as_ref().unwrap_or(prev)).ok()?;
        if !next.converged() {
            return None;
        }
        cur = Some(next);
    }
    let mut st = cur?;
    st.path.insert(0, format!("continued in {n} sub-steps"));
    Some(st)
}

/// The better state from the scene's cold starts, re-solved in other charts if the scene
/// prefers; the last start's error if none could be solved.
fn best_start<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
) -> Result<State<S>, SceneError> {
    let mut best: Option<State<S>> = None;
    let mut err = None;
    for start in S::cold_starts(spec) {
        match start.and_then(|s| solve(settings, s)) {
            Ok(st) => {
                best = Some(match best {
                    None => st,
                    Some(b) => better(b, st),
                })
            }
            Err(e) => err = Some(e),
        }
    }
    match best {
        Some(b) => Ok(S::choose_charts(spec, settings, b)),
        None => Err(err.unwrap_or_else(|| SceneError::Shape("the scene has no cold start".into()))),
    }
}

/// The best of the scene's analytic starts alone, on its coarse grid first and refined
/// (no continuation from the fallback u, which follows the branch of the easy state): a
/// state of another branch than that one, such as the deep branch beyond a jump.
pub fn from_starts<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
) -> Result<State<S>, SceneError> {
    let refined = S::coarse(spec).and_then(|c| {
        let coarse = best_start::<S>(&c, settings).ok()?;
        coarse
            .converged()
            .then(|| S::step(spec, settings, &coarse).ok())?
    });
    match refined {
        Some(st) if st.is_physical() => Ok(st),
        // (A coarse shape the fine grid does not continue: the starts on the fine grid.)
        Some(st) => Ok(better(st, best_start(spec, settings)?)),
        None => best_start(spec, settings),
    }
}

/// Solve from the scene's analytic starts. Fine grids first solve a coarse grid (nested
/// iteration: each of its iterations is cheap, and the fine grid then starts close to its
/// solution). If no start reaches a physical state, continue from the scene's fallback u
/// (an easy state) and keep the better.
pub fn cold<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
) -> Result<State<S>, SceneError> {
    cold_with(spec, settings, BRACKET)
}

/// [`cold`], a branch end on this grid bracketed to `bracket`.
fn cold_with<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    bracket: f64,
) -> Result<State<S>, SceneError> {
    if let Some(c) = S::coarse(spec) {
        let coarse = cold_with::<S>(&c, settings, COARSE_BRACKET)?;
        if coarse.branch_end.is_some() {
            return finish_on(spec, settings, coarse).or_else(|_| best_start(spec, settings));
        }
        // A refinement that cannot start (a grid the coarse shape does not fit) falls
        // back to the analytic starts, as one that does not converge does.
        if coarse.converged()
            && let Ok(mut fine) = S::step(spec, settings, &coarse)
            && fine.converged()
        {
            let note = format!("refined from a {}-point solution", c.points);
            fine.path.insert(0, note);
            return Ok(fine);
        }
    }
    if spec.u > S::FALLBACK.follow_above
        && let Ok(st) = fallback(spec, settings, bracket)
    {
        return Ok(st);
    }
    let direct = best_start(spec, settings);
    if direct.as_ref().is_ok_and(State::is_physical) || spec.u == S::FALLBACK.u {
        return direct;
    }
    match (direct, fallback(spec, settings, bracket)) {
        (Ok(d), Ok(c)) => Ok(better(d, c)),
        (Err(_), Ok(c)) => Ok(c),
        (Ok(mut d), Err(e)) => {
            d.path.push(e);
            Ok(d)
        }
        (Err(e), Err(_)) => Err(e),
    }
}

/// A state this far past the branch end on the coarse grid is past it on the fine grid
/// too: the end moved by 1e-3 in u from 250 to 1000 points at ρ = 0.1 (measured).
pub const END_MARGIN: f64 = 0.05;
/// A coarse grid brackets a branch end only as well as [`END_MARGIN`] needs (the fine grid
/// brackets it to 1e-3 where a state is near it).
pub const COARSE_BRACKET: f64 = 0.5 * END_MARGIN;

/// Follow the branch of `from` to `spec.u`, bracketing its end to `bracket`: the state
/// there, or the branch's last state with where it ended (if it ended in envelopment); None
/// if it ended otherwise.
pub fn follow_to<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    from: State<S>,
    bracket: f64,
) -> Option<State<S>> {
    let how = FollowSettings {
        bracket,
        ..FollowSettings::default()
    };
    let f = follow(&from, spec.u, settings, &how);
    let (end, wrapping) = (f.end(from.model.spec.points), f.ends_wrapping());
    let mut last = f.last.unwrap_or(from);
    last.path
        .push(format!("followed in u in {} steps", f.solves));
    match end {
        None => Some(last),
        Some(e) if wrapping => Some(jump_or_end(spec.u, settings, last, e)),
        Some(_) => None,
    }
}

/// Past the end `e` of the open branch of `last`: the state a step from it to `u` lands on
/// if that is physical (another branch, e.g. a neck on a thick floor, which the record then
/// weighs against E_env), else `last` marked with the branch end.
fn jump_or_end<S: Scene>(
    u: f64,
    settings: &Settings,
    mut last: State<S>,
    e: BranchEnd,
) -> State<S> {
    let target = last.model.spec.at(last.model.spec.rho, u);
    // (Capped as the follow's steps are: a step that lands on a state does so quickly.)
    let capped = FollowSettings::default().capped(settings);
    let other = warm(&target, &capped, &last).map(|o| S::choose_charts(&target, &capped, o));
    if let Ok(mut other) = other
        && other.is_physical()
    {
        other
            .path
            .insert(0, format!("{}; a step across it to u = {u}", e.describe()));
        return other;
    }
    last.path.push(e.describe());
    last.branch_end = Some(e);
    last
}

/// Follow the branch from a cold state at the scene's fallback u to `spec.u`, on the
/// scene's coarse grid where it has one: the state there refined to `spec`'s grid, or the
/// branch's last state with where it ended. Near a coarse end the fine grid follows again.
fn fallback<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    bracket: f64,
) -> Result<State<S>, String> {
    let grid = S::coarse(spec).unwrap_or_else(|| spec.clone());
    fallback_on(spec, &grid, settings, bracket)
}

/// [`fallback`] on `grid`; where the refinement from it fails (the tube at ρ = 0.0025,
/// u = 4 from 1000 onto 4000 points), again on `spec`'s own grid.
fn fallback_on<S: Scene>(
    spec: &Spec<S::Options>,
    grid: &Spec<S::Options>,
    settings: &Settings,
    bracket: f64,
) -> Result<State<S>, String> {
    let f = S::FALLBACK;
    let start = cold::<S>(&grid.at(spec.rho, f.u), settings).map_err(|e| e.to_string())?;
    if !start.is_physical() {
        return Err(format!("no physical state at the fallback u = {}", f.u));
    }
    let bracket = match grid.points == spec.points {
        true => bracket,
        false => COARSE_BRACKET,
    };
    // A branch that ends short of envelopment (a jump to deeper wrapping): step across.
    let Some(coarse) = follow_to(spec, settings, start, bracket) else {
        return stepwise(spec, settings);
    };
    match grid.points == spec.points {
        true => Ok(coarse),
        false => finish_on(spec, settings, coarse)
            .or_else(|e| fallback_on(spec, spec, settings, bracket).map_err(|_| e)),
    }
}

/// The state of `spec` from a state of the same branch on a coarser grid: refined, and
/// followed on to `spec.u` if the coarse branch ended near it; a coarse branch end far below
/// `spec.u` (by [`END_MARGIN`]) is the answer as it is.
fn finish_on<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    coarse: State<S>,
) -> Result<State<S>, String> {
    if coarse
        .branch_end
        .is_some_and(|e| spec.u - e.above > END_MARGIN)
    {
        return Ok(coarse);
    }
    let here = spec.at(spec.rho, coarse.model.spec.u);
    let stopped = || format!("the refined branch stopped short of u = {}", spec.u);
    let fine = S::step(&here, settings, &coarse)
        .ok()
        .filter(State::is_physical)
        .ok_or_else(stopped)?;
    match fine.model.spec.u == spec.u {
        true => Ok(fine),
        false => follow_to(spec, settings, fine, BRACKET).ok_or_else(stopped),
    }
}

/// Continue from a cold state at the scene's fallback u towards `spec.u` in steps of at
/// most its fallback step (each with the scene's own retries); the state at `spec.u` if
/// every step converged, else a line saying where the continuation stopped.
fn stepwise<S: Scene>(spec: &Spec<S::Options>, settings: &Settings) -> Result<State<S>, String> {
    let f = S::FALLBACK;
    let start = spec.at(spec.rho, f.u);
    let mut cur = cold::<S>(&start, settings).map_err(|e| e.to_string())?;
    let steps = ((spec.u - f.u).abs() / f.step).ceil().max(1.0) as usize;
    for k in 1..=steps {
        if !cur.converged() {
            break;
        }
        let u = match k == steps {
            true => spec.u,
            false => f.u + (spec.u - f.u) * k as f64 / steps as f64,
        };
        match S::step(&spec.at(spec.rho, u), settings, &cur) {
            Ok(next) => cur = next,
            Err(e) => {
                return Err(format!(
                    "the continuation from u = {} failed at u = {u}: {e}",
                    f.u
                ));
            }
        }
    }
    if !(cur.converged() && cur.model.spec.u == spec.u) {
        return Err(format!(
            "the continuation from u = {} stopped at u = {}: {}",
            f.u, cur.model.spec.u, cur.solution.message
        ));
    }
    cur.path
        .insert(0, format!("continued from u = {} in {steps} steps", f.u));
    Ok(cur)
}

/// The continuation a sweep takes from a neighbouring state: a warm step, and a cold solve
/// if that does not converge (the better of the two).
pub fn from_neighbour<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
) -> Result<State<S>, SceneError> {
    let st = S::step(spec, settings, prev)?;
    if st.is_physical() {
        return Ok(st);
    }
    // (Only a step in u alone is followed: an L-scan or a step in ρ is not a branch in u.)
    if prev.is_physical()
        && prev.model.spec.steps_in_u_to(spec)
        && let Some(f) = follow_to(spec, settings, State::clone_of(prev), BRACKET)
    {
        return Ok(better(st, f));
    }
    if st.converged() {
        return Ok(st);
    }
    Ok(match cold(spec, settings) {
        Ok(c) => better(st, c),
        Err(_) => st,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::single::{Single, SingleSpec};

    /// At ρ = 0.1, m̃ = 0.25, u = 2.25 (500 points) one branch start converges and the
    /// re-solve on the grid refitted to it does not (it ran 200 iterations before
    /// [`REFIT_ITERATIONS`], and the state it came from was lost): every start that went
    /// through a refit must come back converged, refits happening only after convergence,
    /// and the one whose re-solve failed on the grid it converged on (a refit always moves
    /// the grid, so that grid is the start's).
    #[test]
    fn a_refit_never_loses_a_converged_state() {
        let mut spec = SingleSpec::new(0.1, 2.25, 500);
        spec.options.spontaneous_curvature = 0.25;
        let settings = Settings::default();
        let (mut refitted, mut kept) = (0, 0);
        for start in Single::branch_starts(&spec) {
            let start = start.expect("a start");
            let grid = start.model.grid.clone();
            let st = solve(&settings, start).expect("a solve");
            // (A path of the start and its solve alone had no refit.)
            if st.path.len() > 2 {
                refitted += 1;
                assert!(st.converged(), "{:?}", st.path);
                kept += usize::from(st.model.grid == grid);
            }
        }
        assert!(refitted > 0, "some start was refitted");
        assert!(
            kept > 0,
            "some refit's re-solve failed and its state kept its grid"
        );
    }
}
