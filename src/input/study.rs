//! A sweep's studies beyond the grid (docs/studies.md): `[optimize]`, a search per grid point
//! over decision variables for the actuation schedule that minimises a metric, and
//! `[monte_carlo]`, samples per grid point over random inputs for the strike probability. Both
//! are read and checked here, with the sweep file's line and key; `batch::study` runs them.

use crate::error::Result;
use crate::input::source::{Check, SourceMap};
use crate::records::CaseMetrics;
use serde::Deserialize;
use toml::Value;

/// The most evaluations one grid point's search may take.
pub const MAX_EVALUATIONS: usize = 10_000;
/// The most samples per grid point (and per candidate).
pub const MAX_SAMPLES: usize = 100_000;
/// The most runs one study may take (grid points × evaluations × samples): a hundred times a
/// sweep's most cases, since a run's row is as small as a case's.
pub const MAX_RUNS: usize = 100_000_000;

/// The `[optimize]` table as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeFile {
    minimize: String,
    #[serde(default)]
    subject_to: Vec<String>,
    method: Option<String>,
    #[serde(default = "default_max_evaluations")]
    max_evaluations: usize,
    tolerance: Option<f64>,
    #[serde(default)]
    reference: Vec<Value>,
    #[serde(default)]
    variable: Vec<VariableFile>,
}

fn default_max_evaluations() -> usize {
    24
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VariableFile {
    key: String,
    bounds: [f64; 2],
}

/// The `[monte_carlo]` table as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloFile {
    samples: usize,
    #[serde(default)]
    seed: u64,
    #[serde(default = "default_confidence")]
    confidence: f64,
    #[serde(default = "default_risk")]
    risk: f64,
    #[serde(default)]
    draw: toml::Table,
}

fn default_confidence() -> f64 {
    0.95
}

fn default_risk() -> f64 {
    0.05
}

/// A search per grid point.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimize {
    pub variables: Vec<Variable>,
    pub objective: Objective,
    pub constraints: Vec<Constraint>,
    pub method: Method,
    /// Per grid point, the reference points included (with Monte Carlo: candidates, each of
    /// `samples` runs).
    pub max_evaluations: usize,
    /// When the search stops: the bracket's width in the variable's units (one variable), or the
    /// spread of the simplex's objective values (Nelder–Mead).
    pub tolerance: f64,
    /// Points evaluated first, in variable order: the thesis's rule (e.g. the multipliers of
    /// Tables 9.6–9.9). The search brackets (Nelder–Mead: starts from) the best of them, and the
    /// optimum table reports it.
    pub reference: Vec<Vec<f64>>,
}

/// A decision variable: a numeric key of the case table and its bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub key: String,
    pub lower: f64,
    pub upper: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Brent's parabolic interpolation with golden-section steps (one variable).
    Brent,
    GoldenSection,
    /// The downhill simplex, for any number of variables; points outside the bounds are
    /// evaluated at the nearest point inside and penalised by their distance.
    NelderMead,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Brent => "brent",
            Method::GoldenSection => "golden-section",
            Method::NelderMead => "nelder-mead",
        }
    }
}

/// A per-case quantity: a metric of [`CaseMetrics`], or its magnitude.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricExpr {
    pub metric: &'static str,
    pub abs: bool,
}

impl MetricExpr {
    pub fn value(&self, metrics: &CaseMetrics) -> f64 {
        let v = metrics
            .values()
            .iter()
            .find(|(name, _)| *name == self.metric)
            .map_or(f64::NAN, |(_, v)| *v);
        if self.abs {
            v.abs()
        } else {
            v
        }
    }
}

impl std::fmt::Display for MetricExpr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.abs {
            write!(f, "abs({})", self.metric)
        } else {
            f.write_str(self.metric)
        }
    }
}

/// A statistic over a grid point's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Statistic {
    Mean,
    /// The 95th percentile (linear interpolation between order statistics).
    P95,
    Max,
}

/// What a search minimises or bounds: one case's quantity, or with Monte Carlo a statistic of it
/// over the samples, or the tunnel-strike probability.
#[derive(Clone, Debug, PartialEq)]
pub enum Objective {
    Case(MetricExpr),
    Sampled(Statistic, MetricExpr),
    StrikeProbability,
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Objective::Case(e) => write!(f, "{e}"),
            Objective::Sampled(s, e) => {
                let name = match s {
                    Statistic::Mean => "mean",
                    Statistic::P95 => "p95",
                    Statistic::Max => "max",
                };
                write!(f, "{name}({e})")
            }
            Objective::StrikeProbability => f.write_str("strike_probability"),
        }
    }
}

/// `objective < limit` (or `>`) must hold at the optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    pub objective: Objective,
    pub below: bool,
    pub limit: f64,
}

impl Constraint {
    /// How far `value` lies past the limit; 0 when the constraint holds.
    pub fn violation(&self, value: f64) -> f64 {
        if !value.is_finite() {
            return f64::INFINITY;
        }
        let over = if self.below {
            value - self.limit
        } else {
            self.limit - value
        };
        over.max(0.0)
    }
}

impl std::fmt::Display for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let op = if self.below { "<" } else { ">" };
        write!(f, "{} {op} {}", self.objective, self.limit)
    }
}

/// Samples per grid point over random inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarlo {
    pub samples: usize,
    /// Mixed into every draw: another seed gives another set of samples.
    pub seed: u64,
    /// Of the strike probability's Wilson interval.
    pub confidence: f64,
    /// The strike probability drawn as the contour of the probability plot.
    pub risk: f64,
    /// In key order.
    pub draws: Vec<Draw>,
}

/// A random input: a key of the case table drawn afresh for every sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    pub key: String,
    pub kind: DrawKind,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DrawKind {
    /// An integer in [0, 2³²): a turbulence or sea-state seed.
    Seed,
    /// Uniform in [lower, upper): an initial azimuth, a phase.
    Uniform { lower: f64, upper: f64 },
}

/// The metrics an expression may name: the real-valued columns of the cases table.
fn metric_name(name: &str) -> Option<&'static str> {
    CaseMetrics::default()
        .values()
        .iter()
        .map(|(n, _)| *n)
        .find(|n| *n == name)
}

fn metric_names() -> String {
    CaseMetrics::default()
        .values()
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `metric` or `abs(metric)`.
fn metric_expr(text: &str) -> std::result::Result<MetricExpr, String> {
    let text = text.trim();
    let (inner, abs) = match text.strip_prefix("abs(").and_then(|r| r.strip_suffix(')')) {
        Some(inner) => (inner.trim(), true),
        None => (text, false),
    };
    metric_name(inner)
        .map(|metric| MetricExpr { metric, abs })
        .ok_or_else(|| format!("`{inner}` is not a metric: allowed are {}", metric_names()))
}

/// An objective: `[abs(]metric[)]`, with Monte Carlo `mean(…)`, `p95(…)`, `max(…)` of that or
/// `strike_probability`.
fn objective(text: &str, sampled: bool) -> std::result::Result<Objective, String> {
    let text = text.trim();
    if text == "strike_probability" {
        return if sampled {
            Ok(Objective::StrikeProbability)
        } else {
            Err("strike_probability needs a [monte_carlo] table".into())
        };
    }
    for (name, stat) in [
        ("mean", Statistic::Mean),
        ("p95", Statistic::P95),
        ("max", Statistic::Max),
    ] {
        if let Some(inner) = text
            .strip_prefix(name)
            .and_then(|r| r.trim_start().strip_prefix('('))
            .and_then(|r| r.strip_suffix(')'))
        {
            if !sampled {
                return Err(format!("{name}(…) is a statistic over samples: it needs a [monte_carlo] table"));
            }
            return Ok(Objective::Sampled(stat, metric_expr(inner)?));
        }
    }
    let expr = metric_expr(text)?;
    Ok(if sampled {
        // A bare metric over samples is its mean.
        Objective::Sampled(Statistic::Mean, expr)
    } else {
        Objective::Case(expr)
    })
}

fn constraint(text: &str, sampled: bool) -> std::result::Result<Constraint, String> {
    let (at, below) = match (text.find('<'), text.find('>')) {
        (Some(i), None) => (i, true),
        (None, Some(i)) => (i, false),
        _ => return Err("a constraint is `EXPR < LIMIT` or `EXPR > LIMIT`".into()),
    };
    let rest = text[at + 1..].trim_start_matches('=').trim();
    let limit: f64 = rest
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("`{rest}` is not a finite number"))?;
    Ok(Constraint {
        objective: objective(&text[..at], sampled)?,
        below,
        limit,
    })
}

/// Checks the `[optimize]` table. `settable` checks that a key can be set on the base case and
/// is not swept (the sweep's own check, with its message).
pub fn optimize(
    map: &SourceMap,
    raw: &OptimizeFile,
    sampled: bool,
    settable: &dyn Fn(&str, &str) -> Result<()>,
) -> Result<Optimize> {
    if raw.variable.is_empty() {
        return Err(map.error(
            "optimize",
            "needs at least one [[optimize.variable]] with a key and bounds = [lower, upper]",
        ));
    }
    let mut variables: Vec<Variable> = Vec::new();
    for (i, v) in raw.variable.iter().enumerate() {
        let at = format!("optimize.variable[{i}]");
        settable(&v.key, &format!("{at}.key"))?;
        let [lower, upper] = v.bounds;
        if !(lower.is_finite() && upper.is_finite() && lower < upper) {
            return Err(map.error(
                &format!("{at}.bounds"),
                format!("must be two finite numbers, lower < upper (got [{lower}, {upper}])"),
            ));
        }
        variables.push(Variable {
            key: v.key.clone(),
            lower,
            upper,
        });
    }
    let objective = objective(&raw.minimize, sampled).map_err(|m| map.error("optimize.minimize", m))?;
    let constraints = raw
        .subject_to
        .iter()
        .enumerate()
        .map(|(i, c)| {
            constraint(c, sampled).map_err(|m| map.error(&format!("optimize.subject_to[{i}]"), m))
        })
        .collect::<Result<Vec<_>>>()?;
    let method = match raw.method.as_deref() {
        None if variables.len() == 1 => Method::Brent,
        None => Method::NelderMead,
        Some("brent") => Method::Brent,
        Some("golden-section") => Method::GoldenSection,
        Some("nelder-mead") => Method::NelderMead,
        Some(other) => {
            return Err(map.error(
                "optimize.method",
                format!("`{other}` is not a method: allowed are brent, golden-section (one variable), nelder-mead"),
            ))
        }
    };
    if method != Method::NelderMead && variables.len() != 1 {
        return Err(map.error(
            "optimize.method",
            format!("{} searches one variable ({} given): use nelder-mead", method.name(), variables.len()),
        ));
    }
    if !(1..=MAX_EVALUATIONS).contains(&raw.max_evaluations) {
        return Err(map.error(
            "optimize.max_evaluations",
            format!("must lie in 1…{MAX_EVALUATIONS} (got {})", raw.max_evaluations),
        ));
    }
    let tolerance = match raw.tolerance {
        Some(t) => {
            map.positive("optimize.tolerance", t)?;
            t
        }
        // 0.1 % of the bracket, or of the objective's spread.
        None if method == Method::NelderMead => 1e-3,
        None => 1e-3 * (variables[0].upper - variables[0].lower),
    };
    let mut reference = Vec::new();
    for (i, point) in raw.reference.iter().enumerate() {
        let at = format!("optimize.reference[{i}]");
        let values: Vec<f64> = match point {
            Value::Array(items) => items.iter().filter_map(crate::records::number).collect(),
            v => crate::records::number(v).into_iter().collect(),
        };
        let count_ok = match point {
            Value::Array(items) => items.len() == values.len(),
            _ => values.len() == 1,
        };
        if !count_ok || values.len() != variables.len() {
            return Err(map.error(
                &at,
                format!(
                    "must give a number for each of the {} variables{}",
                    variables.len(),
                    if variables.len() > 1 { ", as a list in their order" } else { "" }
                ),
            ));
        }
        for (value, var) in values.iter().zip(&variables) {
            if !(var.lower..=var.upper).contains(value) {
                return Err(map.error(
                    &at,
                    format!("{} = {value} lies outside its bounds [{}, {}]", var.key, var.lower, var.upper),
                ));
            }
        }
        if reference.contains(&values) {
            return Err(map.error(&at, "is listed twice"));
        }
        reference.push(values);
    }
    if reference.len() > raw.max_evaluations {
        return Err(map.error(
            "optimize.max_evaluations",
            format!(
                "must be at least the {} reference points, which are evaluated first (got {})",
                reference.len(),
                raw.max_evaluations
            ),
        ));
    }
    // Nelder–Mead evaluates its whole first simplex before it can stop: the best reference
    // point (or the bounds' centre) and one more point per variable.
    let first = reference.len().max(1);
    if method == Method::NelderMead && raw.max_evaluations < first + variables.len() {
        return Err(map.error(
            "optimize.max_evaluations",
            format!(
                "nelder-mead needs at least {}: {first} first, then {} for its first simplex (got {})",
                first + variables.len(),
                variables.len(),
                raw.max_evaluations
            ),
        ));
    }
    Ok(Optimize {
        variables,
        objective,
        constraints,
        method,
        max_evaluations: raw.max_evaluations,
        tolerance,
        reference,
    })
}

/// Checks the `[monte_carlo]` table; `settable` as for [`optimize`].
pub fn monte_carlo(
    map: &SourceMap,
    raw: &MonteCarloFile,
    settable: &dyn Fn(&str, &str) -> Result<()>,
) -> Result<MonteCarlo> {
    if !(1..=MAX_SAMPLES).contains(&raw.samples) {
        return Err(map.error(
            "monte_carlo.samples",
            format!("must lie in 1…{MAX_SAMPLES} (got {})", raw.samples),
        ));
    }
    if !(raw.confidence > 0.0 && raw.confidence < 1.0) {
        return Err(map.error(
            "monte_carlo.confidence",
            format!("must lie strictly between 0 and 1 (got {})", raw.confidence),
        ));
    }
    if !(raw.risk > 0.0 && raw.risk < 1.0) {
        return Err(map.error(
            "monte_carlo.risk",
            format!("must lie strictly between 0 and 1 (got {})", raw.risk),
        ));
    }
    if raw.draw.is_empty() {
        return Err(map.error(
            "monte_carlo",
            "needs a [monte_carlo.draw] table: each key a random input, \"seed\" or [lower, upper]",
        ));
    }
    let mut draws = Vec::new();
    for (key, value) in &raw.draw {
        let at = format!("monte_carlo.draw.{key}");
        settable(key, &at)?;
        let kind = match value {
            Value::String(s) if s == "seed" => DrawKind::Seed,
            Value::Array(items) if items.len() == 2 => {
                let lower = crate::records::number(&items[0]);
                let upper = crate::records::number(&items[1]);
                match (lower, upper) {
                    (Some(lower), Some(upper)) if lower.is_finite() && upper.is_finite() && lower < upper => {
                        DrawKind::Uniform { lower, upper }
                    }
                    _ => {
                        return Err(map.error(
                            &at,
                            "a uniform draw is [lower, upper] with finite numbers, lower < upper",
                        ))
                    }
                }
            }
            _ => {
                return Err(map.error(
                    &at,
                    "must be \"seed\" (an integer seed per sample) or [lower, upper] (uniform)",
                ))
            }
        };
        draws.push(Draw {
            key: key.clone(),
            kind,
        });
    }
    Ok(MonteCarlo {
        samples: raw.samples,
        seed: raw.seed,
        confidence: raw.confidence,
        risk: raw.risk,
        draws,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_parse_and_refuse() {
        assert_eq!(
            objective("abs(tip_down_pct_r)", false).unwrap(),
            Objective::Case(MetricExpr { metric: "tip_down_pct_r", abs: true })
        );
        assert_eq!(
            objective("p95( abs(tip_down_pct_r) )", true).unwrap(),
            Objective::Sampled(Statistic::P95, MetricExpr { metric: "tip_down_pct_r", abs: true })
        );
        assert!(objective("p95(tip_down_pct_r)", false).is_err());
        assert!(objective("strike_probability", false).is_err());
        assert!(objective("tip_sideways", false).unwrap_err().contains("tip_down_pct_r"));
        let c = constraint("tip_up_pct_r < 20", false).unwrap();
        assert!(c.below && c.limit == 20.0);
        assert_eq!(c.violation(25.0), 5.0);
        assert_eq!(c.violation(15.0), 0.0);
        assert!(constraint("tip_up_pct_r = 20", false).is_err());
    }
}
