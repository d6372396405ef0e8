//! The study a config file describes: scene, model parameters (single values, lists or
//! ranges to sweep), grid, solver settings and output. Parsing and validation stop at the
//! first problem with an [`InputError`] that names the file, the key, the value and why.

use crate::error::InputError;
use crate::sqp::Settings;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Fewest grid points any scene accepts.
pub const MIN_POINTS: usize = 20;
/// Fewest grid points the single-particle scene accepts.
pub const MIN_POINTS_SINGLE: usize = 100;
/// Most grid points any scene accepts.
pub const MAX_POINTS: usize = 200_000;
/// Most values one swept parameter may take.
pub const MAX_SWEEP: usize = 10_000;
/// Where the free membrane is truncated unless a config says otherwise, in units of R
/// (moving it to 4.5R changes the extrapolated E by < 1e-4).
pub const DEFAULT_OUTER_RADIUS: f64 = 3.0;
/// The neck floor unless a config says otherwise, in units of R.
pub const DEFAULT_NECK_MIN: f64 = 0.005;

/// A whole study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub scene: SceneConfig,
    pub model: ModelConfig,
    #[serde(default)]
    pub grid: GridConfig,
    #[serde(default)]
    pub solver: Settings,
    #[serde(default)]
    pub output: OutputConfig,
    /// Physical units for reporting (the solver works in R = κ = 1).
    #[serde(default)]
    pub units: Option<Units>,
}

/// Which arrangement is minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SceneKind {
    /// One particle wrapped by a membrane that is flat far away.
    Single,
    /// The central particle of a long periodic tube.
    Tube,
    /// A chain of n particles in a tube protruding from the flat membrane.
    Chain,
}

impl std::fmt::Display for SceneKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SceneKind::Single => "single",
            SceneKind::Tube => "tube",
            SceneKind::Chain => "chain",
        })
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    pub kind: SceneKind,
    /// Number of particles (chain only, ≥ 2).
    #[serde(default)]
    pub particles: Option<usize>,
    /// Pin every spacing L to this value (tube and chain), in units of R.
    #[serde(default)]
    pub pin_spacing: Option<f64>,
    /// Enforce L ≥ 2R (default true).
    #[serde(default = "yes")]
    pub hard_sphere: bool,
    /// Radius where the free membrane is truncated, in units of R (default 3).
    #[serde(default)]
    pub outer_radius: Option<f64>,
    /// Smallest neck radius the wrapping constraints allow, in units of R (default 0.005).
    #[serde(default)]
    pub neck_min: Option<f64>,
}

fn yes() -> bool {
    true
}

impl SceneConfig {
    /// The truncation radius of the free membrane.
    pub fn outer_radius(&self) -> f64 {
        self.outer_radius.unwrap_or(DEFAULT_OUTER_RADIUS)
    }

    /// The smallest neck radius the wrapping constraints allow.
    pub fn neck_min(&self) -> f64 {
        self.neck_min.unwrap_or(DEFAULT_NECK_MIN)
    }
}

/// Adhesion range ρ/R and strength u = UR²/κ: each a value, a list, or a range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    pub rho: Values,
    pub u: Values,
}

/// One value, a list of values, or `{ from, to, step }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Values {
    One(f64),
    List(Vec<f64>),
    Range { from: f64, to: f64, step: f64 },
}

/// A range's end counts as on its step grid when (to − from)/step is within this of a whole
/// number (relative): round-off in the division, not a step off.
const ON_GRID: f64 = 1e-9;

/// Digits after the decimal point of the shortest decimal that reads back as `v`.
fn decimals(v: f64) -> usize {
    format!("{v}").split_once('.').map_or(0, |(_, f)| f.len())
}

/// `v` written with `digits` decimals and read back: the number a person writes.
fn as_written(v: f64, digits: usize) -> f64 {
    format!("{v:.digits$}").parse().unwrap_or(v)
}

impl Values {
    /// The values in order. A range's values are from + k·step with the decimals of `from`
    /// and `step` (1.5 + 3 × 0.3 is 2.4, not 2.4000000000000004), both ends included.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Values::One(v) => vec![*v],
            Values::List(v) => v.clone(),
            Values::Range { from, to, step } => {
                let n = ((to - from) / step).round().max(0.0) as usize + 1;
                let d = decimals(*from).max(decimals(*step));
                (0..n)
                    .map(|i| as_written(from + step * i as f64, d))
                    .collect()
            }
        }
    }

    /// For a range whose end is off its step grid, the two nearest ends that are on it.
    fn off_grid_ends(&self) -> Option<(f64, f64)> {
        let Values::Range { from, to, step } = *self else {
            return None;
        };
        let k = (to - from) / step;
        if (k - k.round()).abs() <= ON_GRID * k.abs().max(1.0) {
            return None;
        }
        let d = decimals(from).max(decimals(step));
        let end = |j: f64| as_written(from + step * j, d);
        Some((end(k.floor()), end(k.ceil())))
    }
}

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Values;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, a list of numbers, or a table { from, to, step }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Values, E> {
                Ok(Values::One(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Values, E> {
                Ok(Values::One(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Values, E> {
                Ok(Values::One(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Values, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(Values::List(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Values, A::Error> {
                let (mut from, mut to, mut step) = (None, None, None);
                while let Some(k) = map.next_key::<String>()? {
                    let slot = match k.as_str() {
                        "from" => &mut from,
                        "to" => &mut to,
                        "step" => &mut step,
                        other => {
                            return Err(de::Error::unknown_field(other, &["from", "to", "step"]));
                        }
                    };
                    *slot = Some(map.next_value::<f64>()?);
                }
                Ok(Values::Range {
                    from: from.ok_or_else(|| de::Error::missing_field("from"))?,
                    to: to.ok_or_else(|| de::Error::missing_field("to"))?,
                    step: step.ok_or_else(|| de::Error::missing_field("step"))?,
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// How the profile is discretised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GridKind {
    /// Equal spacing.
    Uniform,
    /// Points gathered where the membrane leaves a particle.
    Graded,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridConfig {
    /// Number of profile points.
    pub points: usize,
    pub kind: GridKind,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self {
            points: 1000,
            kind: GridKind::Uniform,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputConfig {
    /// Where results go (overridden by `--out`).
    pub dir: Option<PathBuf>,
    /// Also solve on the half-resolution grid and report an extrapolated value and error bar.
    pub error_estimate: bool,
}

/// Physical units for reporting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// Particle radius R in nm.
    pub radius_nm: f64,
    /// Bending rigidity κ in k_BT.
    pub kappa_kt: f64,
}

impl Config {
    /// Read, parse and validate a config file.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let name = InputError::file(path);
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(&name, "", None, format!("cannot read the file: {e}")))?;
        Self::parse(&text, &name)
    }

    /// Parse and validate config text; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<Self, InputError> {
        let de = toml::Deserializer::new(text);
        let cfg: Config = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            parse_error(name, text, &path, &inner)
        })?;
        cfg.validate(name)?;
        Ok(cfg)
    }

    /// Check every value against its allowed range.
    pub fn validate(&self, name: &str) -> Result<(), InputError> {
        let err = |key: &str, value: String, reason: &str| {
            Err(InputError::new(name, key, Some(value), reason))
        };
        check_values(name, "model.rho", &self.model.rho, |v| {
            (v > 0.0 && v <= 1.0)
                .then_some(())
                .ok_or("must be > 0 and ≤ 1 (in units of R)")
        })?;
        check_values(name, "model.u", &self.model.u, |v| {
            (v >= 0.0).then_some(()).ok_or("must be ≥ 0")
        })?;
        let p = self.grid.points;
        if !(MIN_POINTS..=MAX_POINTS).contains(&p) {
            return err(
                "grid.points",
                p.to_string(),
                &format!("must be between {MIN_POINTS} and {MAX_POINTS}"),
            );
        }
        if self.scene.kind == SceneKind::Single && p < MIN_POINTS_SINGLE {
            return err(
                "grid.points",
                p.to_string(),
                &format!(
                    "must be at least {MIN_POINTS_SINGLE} for scene single (its wrapped layout \
                     joins three chart pieces; coarser grids do not resolve the contact line)"
                ),
            );
        }
        self.solver.validate().map_err(|e| {
            InputError::new(name, format!("solver.{}", e.key), Some(e.value), e.reason)
        })?;
        match (self.scene.kind, self.scene.particles) {
            (SceneKind::Chain, None) => {
                return Err(InputError::new(
                    name,
                    "scene.particles",
                    None,
                    "missing: a chain needs the number of particles (≥ 2)",
                ));
            }
            (SceneKind::Chain, Some(n))
                if !(2..=crate::scene::chain::MAX_PARTICLES).contains(&n) =>
            {
                return err(
                    "scene.particles",
                    n.to_string(),
                    &format!(
                        "must be between 2 and {} (every spacing is a local variable of every \
                         node)",
                        crate::scene::chain::MAX_PARTICLES
                    ),
                );
            }
            (SceneKind::Single | SceneKind::Tube, Some(n)) if n != 1 => {
                return err(
                    "scene.particles",
                    n.to_string(),
                    "only a chain has several particles (use kind = \"chain\")",
                );
            }
            _ => {}
        }
        if self.scene.kind == SceneKind::Chain
            && let Some(n) = self.scene.particles
            && p < MIN_POINTS_SINGLE * n
        {
            return err(
                "grid.points",
                p.to_string(),
                &format!(
                    "must be at least {MIN_POINTS_SINGLE} per particle for scene chain (the belt \
                     must resolve every contact line)"
                ),
            );
        }
        if let Some(l) = self.scene.pin_spacing {
            if self.scene.kind == SceneKind::Single {
                return err(
                    "scene.pin_spacing",
                    l.to_string(),
                    "a single particle has no spacing",
                );
            }
            if !(l.is_finite() && l > 0.0) {
                return err(
                    "scene.pin_spacing",
                    l.to_string(),
                    "must be a finite number > 0",
                );
            }
            if self.scene.hard_sphere && l < 2.0 {
                return err(
                    "scene.pin_spacing",
                    l.to_string(),
                    "is below 2R, which the hard-sphere bound forbids (set hard_sphere = false \
                     to allow overlapping particles)",
                );
            }
        }
        if let Some(r) = self.scene.outer_radius
            && !(r.is_finite() && (1.5..=100.0).contains(&r))
        {
            return err(
                "scene.outer_radius",
                r.to_string(),
                "must be between 1.5 and 100 (the free membrane must reach beyond the particle)",
            );
        }
        if let Some(r) = self.scene.neck_min
            && !(r.is_finite() && r > 0.0 && r < 0.5)
        {
            return err("scene.neck_min", r.to_string(), "must be > 0 and < 0.5");
        }
        if let Some(u) = &self.units {
            for (k, v) in [
                ("units.radius_nm", u.radius_nm),
                ("units.kappa_kt", u.kappa_kt),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return err(k, v.to_string(), "must be a finite number > 0");
                }
            }
        }
        Ok(())
    }
}

fn check_values(
    name: &str,
    key: &str,
    values: &Values,
    ok: impl Fn(f64) -> Result<(), &'static str>,
) -> Result<(), InputError> {
    if let Values::Range { from, to, step } = values {
        let shown = format!("{{ from = {from}, to = {to}, step = {step} }}");
        if !(step.is_finite() && *step > 0.0) {
            return Err(InputError::new(
                name,
                format!("{key}.step"),
                Some(step.to_string()),
                "must be > 0",
            ));
        }
        if !(from.is_finite() && to.is_finite() && to >= from) {
            return Err(InputError::new(
                name,
                key,
                Some(shown),
                "needs finite from ≤ to",
            ));
        }
        if let Some((below, above)) = values.off_grid_ends() {
            return Err(InputError::new(
                name,
                format!("{key}.to"),
                Some(to.to_string()),
                format!(
                    "is not on the grid from {from} in steps of {step}: the nearest ends are \
                     {below} and {above}"
                ),
            ));
        }
        if (to - from) / step > MAX_SWEEP as f64 {
            return Err(InputError::new(
                name,
                key,
                Some(shown),
                format!("gives more than {MAX_SWEEP} values"),
            ));
        }
    }
    let vals = values.values();
    if vals.is_empty() {
        return Err(InputError::new(
            name,
            key,
            Some("[]".into()),
            "needs at least one value",
        ));
    }
    if vals.len() > MAX_SWEEP {
        return Err(InputError::new(
            name,
            key,
            Some(format!("{} values", vals.len())),
            format!("at most {MAX_SWEEP} values"),
        ));
    }
    for v in vals {
        if !v.is_finite() {
            return Err(InputError::new(
                name,
                key,
                Some(v.to_string()),
                "must be finite",
            ));
        }
        ok(v).map_err(|r| InputError::new(name, key, Some(v.to_string()), r))?;
    }
    Ok(())
}

/// Turn a TOML/serde error into a message with the dotted key and the line.
fn parse_error(name: &str, text: &str, path: &str, e: &toml::de::Error) -> InputError {
    let msg = e.message().trim().replace('\n', "; ");
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let at = line.map(|l| format!(" (line {l})")).unwrap_or_default();
    let join = |field: &str| {
        if path.is_empty() || path == "." {
            field.to_string()
        } else if path == field || path.ends_with(&format!(".{field}")) {
            path.to_string()
        } else {
            format!("{path}.{field}")
        }
    };
    let quoted = |prefix: &str| -> Option<String> {
        let rest = msg.strip_prefix(prefix)?;
        let rest = rest.strip_prefix('`')?;
        Some(rest[..rest.find('`')?].to_string())
    };
    let expected = msg
        .split_once(", expected")
        .map(|(_, r)| r.trim())
        .unwrap_or("");
    if let Some(field) = quoted("unknown field ") {
        return InputError::new(
            name,
            join(&field),
            None,
            format!("unknown key{at}; expected {expected}"),
        );
    }
    if let Some(field) = quoted("missing field ") {
        return InputError::new(name, join(&field), None, format!("missing (required){at}"));
    }
    if let Some(variant) = quoted("unknown variant ") {
        return InputError::new(
            name,
            path,
            Some(format!("\"{variant}\"")),
            format!("not allowed{at}; expected {expected}"),
        );
    }
    let key = if path == "." { "" } else { path };
    let reason = if key.is_empty() {
        format!("not valid TOML{at}: {msg}")
    } else {
        format!("{msg}{at}")
    };
    InputError::new(name, key, None, reason)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_range_includes_both_ends_despite_round_off() {
        let v = Values::Range {
            from: 1.0,
            to: 4.0,
            step: 0.1,
        }
        .values();
        assert_eq!(v.len(), 31);
        assert!((v[30] - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_range_yields_the_decimals_a_person_writes() {
        let r = |from, to, step| Values::Range { from, to, step };
        assert_eq!(
            r(1.5, 3.9, 0.3).values(),
            [1.5, 1.8, 2.1, 2.4, 2.7, 3.0, 3.3, 3.6, 3.9]
        );
        assert_eq!(r(1.0, 1.6, 0.2).values(), [1.0, 1.2, 1.4, 1.6]);
        assert_eq!(r(1.5, 4.0, 0.3).off_grid_ends(), Some((3.9, 4.2)));
        assert_eq!(r(1.0, 4.0, 0.1).off_grid_ends(), None);
    }

    #[test]
    fn defaults_fill_optional_tables() {
        let cfg =
            Config::parse("[scene]\nkind = \"tube\"\n[model]\nrho = 0.1\nu = 3\n", "t").unwrap();
        assert_eq!(cfg.grid, GridConfig::default());
        assert_eq!(cfg.solver, Settings::default());
        assert!(cfg.scene.hard_sphere);
    }
}
