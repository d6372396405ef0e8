//! The config reference: every key of both file forms, its default, its range and which
//! scenes use it. The table in docs/configs.md is this module's [`markdown`] (tests/docs.rs
//! checks that it is; the tests here, that every key listed is accepted by the parser with
//! its example value and that every solver setting is listed with its true default).

use crate::sqp::Settings;

/// One documented key.
#[derive(Clone, Debug)]
pub struct Key {
    /// The key as written: `scene.kind`, `solver.tol`, `sweep.points`, `panel.kind`.
    pub key: &'static str,
    /// An example value (TOML) that the parser accepts.
    pub example: &'static str,
    /// Its default, as a config would write it.
    pub default: String,
    /// The values it accepts.
    pub range: &'static str,
    /// The scenes it applies to.
    pub scenes: &'static str,
    /// What it means.
    pub meaning: &'static str,
}

fn key(
    key: &'static str,
    example: &'static str,
    default: &str,
    range: &'static str,
    scenes: &'static str,
    meaning: &'static str,
) -> Key {
    Key {
        key,
        example,
        default: default.into(),
        range,
        scenes,
        meaning,
    }
}

/// The keys of the one-sweep form (tables `[scene]`, `[model]`, `[grid]`, `[output]`,
/// `[units]`).
#[rustfmt::skip]
fn one_sweep() -> Vec<Key> {
    vec![
        key("scene.kind", "\"chain\"", "required", "single, tube, chain", "all", "the arrangement minimised"),
        key("scene.particles", "[2, 3, 4]", "required for chain", "2 … 8; a value, a list, { from, to, step } or { from, to, per_decade }", "chain", "number of particles"),
        key("scene.pin_spacing", "[2.0, 2.2]", "free (L ≥ 2a, the hard core)", "≥ 2a (2 for spheres); a value, a list, { from, to, step } or { from, to, per_decade }", "tube, chain", "hold every spacing L at this value (R); free spacings rest on the hard core L ≥ 2a (2R for spheres)"),
        key("scene.outer_radius", "4.0", "3 (6 under tension)", "1.5 … 100 (beyond 6: 80 points per R)", "single, chain", "truncation radius of the free membrane (R)"),
        key("model.rho", "[0.01, 0.1]", "required (or range_nm)", "[0.001, 1]; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "range of the adhesion potential ρ/R"),
        key("model.u", "{ from = 1.0, to = 2.0, step = 0.5 }", "required (or U_kT_per_nm2)", "≥ 0; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "rescaled adhesion energy u = UR²/κ"),
        key("model.membrane_thickness", "0.1", "0.005", "(0, 0.5); a value, a list, { from, to, step } or { from, to, per_decade }", "all", "bilayer thickness t (R): the floor of every neck; a neck on it is a tight neck"),
        key("model.sigma", "{ from = 0.0, to = 1.0, step = 0.1 }", "0", "[0, 100]; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "membrane tension σ̃ = σR²/κ: E gains σ̃ΔA (single, chain: area beyond the projection, with the far field beyond the truncation; tube: σ̃A per period)"),
        key("model.range_nm", "1.0", "—", "(0, radius_nm]; needs [units]", "all", "range of the potential in nm, instead of rho"),
        key("model.U_kT_per_nm2", "0.6", "—", "≥ 0; needs [units]", "all", "adhesion energy per area in k_BT/nm², instead of u"),
        key("model.repulsion", "{ strength = 0.5, range = 0.1 }", "none", "strength ≥ 0 (ε, κ), range in (0, 5] (λ_D, R); or range_nm (the Debye length in nm) with [units]; each a value, a list, { from, to, step } or { from, to, per_decade }", "tube, chain", "screened repulsion ε e^(−s/λ_D) between particles on their gap s along the axis (every pair within 40 λ_D; tube: per particle)"),
        key("model.aspect", "[1.0, 1.5, 2.0]", "1", "[1, 3]; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "the particles' aspect α = a/b: prolate spheroids with semi-axis a = αR along the axis and b = R across it (1: spheres); hard core L ≥ 2a, wrapped fraction of the spheroid's area, a single particle wrapped tip first"),
        key("model.spontaneous_curvature", "[-0.2, 0.0, 0.2]", "0", "[−2, 2]; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "spontaneous curvature m̃ = mR of the bilayer (> 0: it curves around the particles, which favours wrapping): E_be = 2∫(M − m̃)² dA less the flat membrane's 2m̃² per unit of the area the profile spans; excess area costs σ̃ + 2m̃² (docs/model.md)"),
        key("model.spontaneous_curvature_per_nm", "0.01", "—", "needs [units]; a value, a list, { from, to, step } or { from, to, per_decade }", "all", "spontaneous curvature m in 1/nm, instead of spontaneous_curvature"),
        key("model.sigma_mN_per_m", "0.1", "—", "≥ 0; needs [units] with κ in J (kappa_J, or kappa_kT and temperature_K); a value, a list, { from, to, step } or { from, to, per_decade }", "all", "membrane tension σ in mN/m, instead of sigma"),
        key("grid.points", "400", "1000", "20 … 200000; single ≥ 100; chain ≥ 100 per particle", "all", "profile points"),
        key("grid.kind", "\"graded\"", "\"uniform\"", "uniform, graded", "single", "points gathered at the contact line"),
        key("output.dir", "\"results/x\"", "results/<config name>", "a path", "all", "where results go (`--out` overrides)"),
        key("output.error_estimate", "true", "false", "true, false", "all", "also solve on the half grid: extrapolated E and a GCI error bar"),
        key("output.profiles", "\"all\"", "all (no panels), panels (with panels)", "all, panels, none", "all", "where profiles and densities go: every state's in each sweep's profiles.csv and densities.csv (all), only those plotted, in the panels' CSVs (panels), nowhere (none)"),
        key("output.tube_periods", "3", "1", "1 … 100", "tube", "periods of a tube written to profiles.csv"),
        key("output.max_states", "200000", "100000", "≥ 1", "all", "`run` refuses a study of more states (check says so, with its estimate)"),
        key("output.max_hours", "8.0", "2", "> 0", "all", "`run` refuses a study whose estimated time on this machine is longer (hours)"),
        key("units.radius_nm", "10.0", "—", "> 0", "all", "particle radius R in nm"),
        key("units.kappa_kT", "20.0", "—", "> 0", "all", "bending rigidity κ in k_BT"),
        key("units.kappa_J", "8.3e-20", "—", "> 0; needs temperature_K", "all", "bending rigidity κ in J, instead of kappa_kT"),
        key("units.temperature_K", "300.0", "—", "> 0", "all", "temperature (converts kappa_J, and sigma_mN_per_m with kappa_kT)"),
    ]
}

/// The solver settings with their defaults.
#[rustfmt::skip]
fn solver() -> Vec<Key> {
    let d = Settings::default();
    let f = |v: f64| format!("{v:e}");
    vec![
        key("solver.tol", "1e-6", &f(d.tol), "(0, 1)", "all", "tolerance on the scaled KKT residuals: feasibility, complementarity, and stationarity by the gradient or by the undamped Newton step (‖p‖∞/(1 + ‖x‖∞), with the predicted decrease ≤ tol·(1 + |f|))"),
        key("solver.decrease_tol", "1e-12", &f(d.decrease_tol), "> 0", "all", "converged when feasible and the predicted decrease is below this × (1 + |f|) where no residual test passes (the round-off floor)"),
        key("solver.max_iterations", "100", &d.max_iterations.to_string(), "≥ 1", "all", "most SQP iterations"),
        key("solver.qp_tol", "1e-9", &f(d.qp_tol), "> 0", "all", "Clarabel's tolerance per QP"),
        key("solver.qp_max_iterations", "100", &d.qp_max_iterations.to_string(), "≥ 1", "all", "most interior-point iterations per QP"),
        key("solver.delta_init", "1e-3", &f(d.delta_init), "> 0", "all", "first Hessian shift tried (in units of the variable metric)"),
        key("solver.delta_growth", "5.0", &d.delta_growth.to_string(), "> 1", "all", "growth of the shift per failed factorisation"),
        key("solver.delta_max", "1e10", &f(d.delta_max), "> 0", "all", "largest shift before giving up"),
        key("solver.armijo", "1e-3", &f(d.armijo), "(0, 0.5)", "all", "Armijo constant of the line search"),
        key("solver.min_step", "1e-10", &f(d.min_step), "> 0", "all", "smallest step length of the line search"),
        key("solver.second_order_correction", "false", &d.second_order_correction.to_string(), "true, false", "all", "second-order correction when a full step is rejected"),
        key("solver.max_penalty", "1e10", &f(d.max_penalty), "> 0", "all", "largest l1 penalty of the elastic QP"),
        key("solver.polish", "false", &d.polish.to_string(), "true, false", "all", "refine QP answers by the active-set solve"),
        key("solver.near_feasibility", "1e-3", &f(d.near_feasibility), "> 0", "all", "l1 violation below which steps cut short by the line search raise a damping"),
        key("solver.active_set_max_rows", "50", &d.active_set_max_rows.to_string(), "≥ 0", "all", "largest working set of the active-set QP"),
        key("solver.verbose", "true", &d.verbose.to_string(), "true, false", "all", "one line per SQP iteration on stderr"),
    ]
}

/// The keys of the study form: `[[sweep]]`, `[[derived]]` and `[[panel]]` entries (with the
/// shared `[solver]`, `[output]`, `[units]` tables above).
#[rustfmt::skip]
fn study() -> Vec<Key> {
    vec![
        key("sweep.name", "\"tube\"", "required", "unique in the study", "all", "the sweep's folder, and how formulas and panels refer to it"),
        key("sweep.scene", "\"chain\"", "required", "single, tube, chain", "all", "the arrangement minimised"),
        key("sweep.rho", "0.1", "required (or range_nm)", "as model.rho", "all", "ρ/R: a value, a list or a range"),
        key("sweep.u", "[2.0, 3.0]", "required (or U_kT_per_nm2)", "as model.u", "all", "u: a value, a list or a range"),
        key("sweep.range_nm", "1.0", "—", "as model.range_nm", "all", "range in nm, instead of rho"),
        key("sweep.U_kT_per_nm2", "0.6", "—", "as model.U_kT_per_nm2", "all", "U in k_BT/nm², instead of u"),
        key("sweep.sigma_mN_per_m", "0.1", "—", "as model.sigma_mN_per_m", "all", "σ in mN/m, instead of sigma"),
        key("sweep.points", "400", "1000", "as grid.points", "all", "profile points"),
        key("sweep.grid", "\"graded\"", "\"uniform\"", "uniform, graded", "single", "the grid"),
        key("sweep.particles", "2", "required for chain", "as scene.particles", "chain", "number of particles"),
        key("sweep.pin_spacing", "[2.0, 2.2]", "free", "as scene.pin_spacing", "tube, chain", "hold every spacing at this value"),
        key("sweep.outer_radius", "4.0", "3 (6 under tension)", "1.5 … 100 (beyond 6: 80 points per R)", "single, chain", "truncation radius"),
        key("sweep.membrane_thickness", "0.1", "0.005", "as model.membrane_thickness", "all", "bilayer thickness t (R)"),
        key("sweep.repulsion", "{ strength = 0.5, range = 0.1 }", "none", "as model.repulsion", "tube, chain", "pair repulsion between neighbouring particles"),
        key("sweep.aspect", "2.0", "1", "as model.aspect", "all", "the particles' aspect α = a/b (prolate spheroids)"),
        key("sweep.sigma", "[0.0, 0.5, 1.0]", "0", "as model.sigma", "all", "membrane tension σ̃ = σR²/κ"),
        key("sweep.spontaneous_curvature", "[-0.2, 0.2]", "0", "as model.spontaneous_curvature", "all", "spontaneous curvature m̃ = mR"),
        key("sweep.spontaneous_curvature_per_nm", "0.01", "—", "as model.spontaneous_curvature_per_nm", "all", "m in 1/nm, instead of spontaneous_curvature"),
        key("sweep.error_estimate", "true", "output.error_estimate", "true, false", "all", "error estimate of this sweep"),
        key("derived.name", "\"delta_E\"", "required", "a file name", "—", "the table `<name>.csv`"),
        key("derived.formula", "\"tube - single\"", "required", "a − b + 2 c over sweep names", "—", "a linear combination of the sweeps' energies at each point: the rows are the points of the sweep that varies every key the others vary, each other sweep's state the one at the same values of the keys it varies"),
        key("panel.name", "\"fig5b\"", "required", "a file name", "—", "the plot `<name>.svg`/`.png` and its data `<name>.csv`"),
        key("panel.kind", "\"potential\"", "required", "potential, curves, derived, profiles, densities, views3d, chain_energy, chain_increment, chain_spacings, constraint_table, interaction, bound, phases, gain, compare, compare_derived, scan, scan_derived, transitions, convergence", "—", "what the panel draws; the keys of each kind are in configs/*.toml"),
        key("panel.caption", "\"…\"", "empty", "text", "—", "the caption in the figure's README"),
        key("panel.x_label", "\"u\"", "the kind's", "rich text: E_{tube}, x^{2}", "—", "x-axis label"),
        key("panel.y_label", "\"ΔE (κ)\"", "the kind's", "rich text", "—", "y-axis label"),
    ]
}

/// Every documented key.
pub fn keys() -> Vec<Key> {
    [one_sweep(), solver(), study()].concat()
}

/// The reference as a markdown table.
pub fn markdown() -> String {
    let mut out =
        String::from("| key | default | range | scenes | meaning |\n|---|---|---|---|---|\n");
    for k in keys() {
        out += &format!(
            "| `{}` | {} | {} | {} | {} |\n",
            k.key, k.default, k.range, k.scenes, k.meaning
        );
    }
    out += "\n| panel kind | draws | keys (optional in brackets) | example |\n|---|---|---|---|\n";
    for k in panel_kinds() {
        out += &format!(
            "| `{}` | {} | {} | `{}` |\n",
            k.kind, k.draws, k.keys, k.example
        );
    }
    out
}

/// One kind of `[[panel]]`: what it draws and its keys besides name, kind, caption and labels.
pub struct PanelKind {
    /// The `kind` a panel table names.
    pub kind: &'static str,
    /// What it draws.
    pub draws: &'static str,
    /// The keys it takes.
    pub keys: &'static str,
    /// Its keys as a TOML inline table, for a study with sweeps `s` (single), `t` (tube) and
    /// `c` (a chain of two) at ρ = 0.1, u = 2 and 3, `l` (tube, L pinned at 2.0 and 2.2R,
    /// u = 3), and the derived `dE = t - s`.
    pub example: &'static str,
}

/// Every panel kind (a test parses each example).
#[rustfmt::skip]
pub fn panel_kinds() -> Vec<PanelKind> {
    let k = |kind, draws, keys, example| PanelKind {
        kind,
        draws,
        keys,
        example,
    };
    vec![
        k("potential", "the Morse potential V(d)/U against d/ρ", "—", "{}"),
        k("curves", "a quantity against a key the sweep varies (x, default u), one curve per value of the other keys it varies, error bars on energies", "sweep, y (E, E_be, E_ad, wrapped_fraction, contact_angle_deg, neck_radius, L, dE_dL, E_per_particle, multiplier: the columns of results.csv), [x: rho, u, sigma, spontaneous_curvature, aspect, membrane_thickness, repulsion.strength, repulsion.range, particles, pin_spacing], [rho], [lines: zero, contact_limit, bending_bound]", "{ sweep = \"s\", y = \"E\", lines = [\"contact_limit\"] }"),
        k("derived", "a derived quantity against a key its sweeps vary (x, default u) with its error bars, one curve per value of the other keys", "derived, [x (as for curves)], [rho], [lines]", "{ derived = \"dE\", x = \"u\", lines = [\"zero\"] }"),
        k("profiles", "profiles of states at one ρ (tubes: three periods)", "sweep, u (list), [rho: the sweep's first], [r_max]", "{ sweep = \"t\", u = [2.0, 3.0] }"),
        k("densities", "an energy density against z", "sweep, density (e_be, e_ad, e), [rho], [u], [z_max], [lines]", "{ sweep = \"t\", density = \"e_be\", u = [3.0], lines = [\"bending_bound\"] }"),
        k("views3d", "shaded 3D views side by side, with OBJ meshes", "states: list of { sweep, u, [rho], [title] }", "{ states = [{ sweep = \"s\", u = 3.0 }, { sweep = \"c\", u = 3.0 }] }"),
        k("chain_energy", "E_np/n against n beside (E_1p + (n − 1)E_tube)/n", "chains (sweep names), single, tube, u (list), [rho]", "{ chains = [\"c\"], single = \"s\", tube = \"t\", u = [3.0] }"),
        k("chain_increment", "E_np − E_(n−1)p − E_tube against n", "chains, single, tube, u (list), [rho]", "{ chains = [\"c\"], single = \"s\", tube = \"t\", u = [3.0] }"),
        k("chain_spacings", "the spacings L_k along each chain", "chains, u (list), [rho]", "{ chains = [\"c\"], u = [2.0] }"),
        k("constraint_table", "tube optima side by side with their phase, branch, L, dE/dL and active constraints with multipliers: a CSV and its picture (cells tinted by what holds L: hard core, pin, enveloped)", "sweeps (tube sweeps), [u (list): default every u of the first]", "{ sweeps = [\"t\"] }"),
        k("interaction", "at one ρ, E_tube(L) − E_tube(L*) against a pinned L, one curve per u: each L its equilibrium, jumps as breaks, enveloped stretches dashed, metastable states as markers; the free optimum L*, the hard core and the tangent of slope dE/dL at 2R", "sweep (a tube sweep over pin_spacing), free (a tube sweep with L free at the same ρ, u), rho, [l_max: the largest L drawn]", "{ sweep = \"l\", free = \"t\", rho = 0.1 }"),
        k("bound", "the free optimum against u per ρ: L* (`<name>_L`) and the hard core's multiplier dE/dL, 0 where L is free (`<name>_dE_dL`), with the u where L leaves 2R (`<name>_leave.csv`)", "sweep (a tube sweep, L free), [rho]", "{ sweep = \"t\" }"),
        k("phases", "the wrapping phase diagram over (log ρ, u), or over (key, u) at one ρ: the single particle's equilibrium by class, read off the branches transitions follows in each column, as polygons between the transition lines bracketed to 1e-3, and ΔE in bands; the sweeps' states listed with the class the diagram gives them", "single, tube (sweep names), derived (ΔE), [levels (κ): the band edges], [rho: the columns, a list or a range; default the tube sweep's], [along (sigma, spontaneous_curvature, aspect, membrane_thickness) with values (a list or a range): the columns, at the one ρ of rho]", "{ single = \"s\", tube = \"t\", derived = \"dE\", levels = [-1.0] }"),
        k("gain", "where the tube's gain vanishes for tight necks: per thickness t and ρ the u from which ΔE = 0 (both states enveloped), against ρ and as lines of equal u in the (ρ, t) plane", "tube (a tube sweep: points, options), thickness (list, R), rho (a list or a range), levels (u of the lines)", "{ tube = \"t\", thickness = [0.1], rho = [0.1], levels = [4.0] }"),
        k("compare", "a quantity of several sweeps against u at one ρ, a labelled curve per sweep", "sweeps (list), labels (one each), y (as for curves), rho, [lines]", "{ sweeps = [\"s\", \"s\"], labels = [\"a\", \"b\"], y = \"E\", rho = 0.1 }"),
        k("scan", "a quantity of several sweeps at one u against a parameter that tells them apart (sweep k at x[k], e.g. the aspect), a curve per ρ", "sweeps (list), x (one each), y (as for curves; multiplier: dE/dL where L is held, 0 where it is free), u, rho (list), [lines]", "{ sweeps = [\"s\", \"t\"], x = [1.0, 2.0], y = \"E\", u = 2.0, rho = [0.1] }"),
        k("scan_derived", "several derived quantities at one u against a parameter (derived k at x[k]), a curve per ρ", "derived (list), x (one each), u, rho (list), [lines]", "{ derived = [\"dE\", \"dE\"], x = [1.0, 2.0], u = 3.0, rho = [0.1], lines = [\"zero\"] }"),
        k("compare_derived", "several derived quantities against u at one ρ, a labelled curve each", "derived (list), labels (one each), rho, [lines]", "{ derived = [\"dE\"], labels = [\"a\"], rho = 0.1, lines = [\"zero\"] }"),
        k("transitions", "the single particle's wrapping diagram over (key, u): per (ρ, value of the key) the branch from weak wrapping and the deep branch past its jump, followed over u with their ends and crossings bracketed to 1e-3; E and x against u, and the (key, u) diagram of each ρ", "sweep (a single sweep: points, other keys, solver), rho (list), along (sigma, spontaneous_curvature, aspect, membrane_thickness), values (a list or a range), u ([start, end]), branches_rho, branches (list of values), [contact_limit: { rho = three ρ of one ratio, [points], [values] }: the lines ρ → 0, dashed]", "{ sweep = \"s\", rho = [0.1], along = \"sigma\", values = [0.0, 1.0], u = [1.5, 5.0], branches_rho = 0.1, branches = [1.0] }"),
        k("convergence", "E against points and tolerance, time per cold solve", "u, points (list), tolerances (list), tolerance_points, cases: list of { scene, rho, [graded], [particles], [min_points] }", "{ u = 3.0, points = [250, 500], tolerances = [1e-6], tolerance_points = 500, cases = [{ scene = \"single\", rho = 0.1 }] }"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Study;

    /// Keys that replace another when given (a physical input for its dimensionless one).
    const REPLACES: [(&str, &str); 3] = [
        ("range_nm", "rho"),
        ("U_kT_per_nm2", "u"),
        ("kappa_J", "kappa_kT"),
    ];

    /// `[table]` lines with `field = value` set (and the field it replaces removed).
    fn table<'a>(
        name: &str,
        mut lines: Vec<(&'a str, String)>,
        field: &'a str,
        value: &str,
    ) -> String {
        if let Some((_, gone)) = REPLACES.iter().find(|(f, _)| *f == field) {
            lines.retain(|(k, _)| k != gone);
        }
        lines.retain(|(k, _)| *k != field);
        if !field.is_empty() {
            lines.push((field, value.to_string()));
        }
        let body: Vec<String> = lines.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        format!("{name}\n{}\n", body.join("\n"))
    }

    /// A config of the form the key belongs to with the key set to its example (empty for
    /// keys of derived quantities and panels, which the figure configs exercise).
    fn with(k: &Key) -> String {
        let (t, field) = k.key.split_once('.').unwrap();
        let s = |v: &str| v.to_string();
        // (A chain has most scene keys; a key of tubes or of single particles alone is
        // tried in its scene.)
        let scene = match k.scenes {
            "tube" => vec![("kind", s("\"tube\""))],
            "single" => vec![("kind", s("\"single\""))],
            _ => vec![("kind", s("\"chain\"")), ("particles", s("2"))],
        };
        let model = vec![("rho", s("0.1")), ("u", s("3"))];
        let mut units = vec![("radius_nm", s("10.0")), ("kappa_kT", s("20.0"))];
        // κ in J (kappa_J, or kappa_kT at a temperature) converts these.
        if field == "kappa_J" || field == "sigma_mN_per_m" {
            units.push(("temperature_K", s("300.0")));
        }
        let ex = k.example;
        let (sc, mo, un) = (scene.clone(), model.clone(), units.clone());
        let other = |name: &str, lines: Vec<(&str, String)>| table(name, lines, "", "");
        match t {
            "scene" => table("[scene]", sc, field, ex) + &other("[model]", mo),
            "model" => {
                other("[scene]", sc) + &table("[model]", mo, field, ex) + &other("[units]", un)
            }
            "units" => {
                other("[scene]", sc) + &other("[model]", mo) + &table("[units]", un, field, ex)
            }
            "sweep" => {
                let mut sw = vec![("name", s("\"a\""))];
                sw.extend(scene.iter().map(|(k, v)| match *k {
                    "kind" => ("scene", v.clone()),
                    _ => (*k, v.clone()),
                }));
                sw.extend(model);
                other("[units]", units) + &table("[[sweep]]", sw, field, ex)
            }
            "derived" | "panel" => String::new(),
            _ => {
                other("[scene]", sc)
                    + &other("[model]", mo)
                    + &table(&format!("[{t}]"), Vec::new(), field, ex)
            }
        }
    }

    #[test]
    fn every_key_listed_is_accepted_with_its_example() {
        for k in keys() {
            let text = with(&k);
            if text.is_empty() {
                continue;
            }
            if let Err(e) = Study::parse(&text, "reference", "x") {
                panic!("{}: {e}\n{text}", k.key);
            }
        }
    }

    #[test]
    fn every_solver_setting_is_listed_with_its_default() {
        let d = serde_json::to_value(Settings::default()).unwrap();
        let listed = solver();
        for (name, value) in d.as_object().unwrap() {
            let k = listed.iter().find(|k| k.key == format!("solver.{name}"));
            let k = k.unwrap_or_else(|| panic!("solver.{name} is not in the reference"));
            let shown: serde_json::Value =
                serde_json::from_str(&k.default).unwrap_or(serde_json::Value::Null);
            let same = match (&shown, value) {
                (serde_json::Value::Number(a), serde_json::Value::Number(b)) => {
                    a.as_f64() == b.as_f64()
                }
                (a, b) => a == b,
            };
            assert!(
                same,
                "solver.{name}: listed {} but the default is {value}",
                k.default
            );
        }
    }

    #[test]
    fn every_panel_kind_parses_with_its_example() {
        let head = "[[sweep]]\nname = \"s\"\nscene = \"single\"\nrho = [0.1]\nu = [2.0, 3.0]\n\
                    [[sweep]]\nname = \"t\"\nscene = \"tube\"\nrho = [0.1]\nu = [2.0, 3.0]\n\
                    [[sweep]]\nname = \"l\"\nscene = \"tube\"\npin_spacing = [2.0, 2.2]\nrho = [0.1]\nu = [3.0]\n\
                    [[sweep]]\nname = \"c\"\nscene = \"chain\"\nparticles = 2\nrho = [0.1]\nu = [2.0, 3.0]\n\
                    [[derived]]\nname = \"dE\"\nformula = \"t - s\"\n";
        for k in panel_kinds() {
            let body = k.example.trim_start_matches('{').trim_end_matches('}');
            let fields = split_top_level(body).join("\n");
            let text = format!(
                "{head}[[panel]]\nname = \"p\"\nkind = \"{}\"\n{fields}\n",
                k.kind
            );
            if let Err(e) = Study::parse(&text, "reference", "x") {
                panic!("panel kind {}: {e}\n{text}", k.kind);
            }
        }
    }

    #[test]
    fn every_panel_kind_is_listed() {
        let text = "[[panel]]\nname = \"p\"\nkind = \"no_such_kind\"\n";
        let err = Study::parse(text, "reference", "x")
            .unwrap_err()
            .to_string();
        let listed: Vec<&str> = panel_kinds().iter().map(|k| k.kind).collect();
        let expected = err
            .split("expected one of")
            .nth(1)
            .unwrap_or_else(|| panic!("{err}"));
        let known: Vec<&str> = expected
            .split(',')
            .map(|k| {
                k.trim()
                    .trim_matches(|c: char| !c.is_alphanumeric() && c != '_')
            })
            .filter(|k| !k.is_empty())
            .collect();
        assert_eq!(known.len(), listed.len(), "{err}");
        for k in known {
            assert!(
                listed.contains(&k),
                "panel kind {k} is not in the reference"
            );
        }
    }

    /// `a = 1, b = [2, 3], c = { d = 4 }` split at the commas outside brackets.
    fn split_top_level(s: &str) -> Vec<String> {
        let (mut parts, mut cur, mut depth) = (Vec::new(), String::new(), 0);
        for c in s.chars() {
            match c {
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(std::mem::take(&mut cur).trim().to_string());
                    continue;
                }
                _ => {}
            }
            cur.push(c);
        }
        if !cur.trim().is_empty() {
            parts.push(cur.trim().to_string());
        }
        parts
    }
}
