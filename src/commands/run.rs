//! `bladesail run CASE.toml`: one rotor manoeuvre, every blade, with its history (Parquet), the
//! four standard history plots (as Fig. 9.14) and the case metrics under the sweep's names.

use crate::batch::case::{BladeRun, Case};
use crate::error::Result;
use crate::output::history::{write_histories, BladeHistory};
use crate::output::plots::{history_plot, Panel, Series};
use crate::records::BladeSample;
use crate::records::CaseMetrics;
use crate::solver::beam_solver::StepStatistics;
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

#[derive(Debug, Serialize)]
pub struct RunReport {
    pub name: String,
    pub rotor: String,
    pub blades: usize,
    pub dt_s: f64,
    pub t_end_s: f64,
    #[serde(flatten)]
    pub metrics: CaseMetrics,
    #[serde(flatten)]
    pub statistics: StepStatistics,
    pub wall_time_s: f64,
    pub history_path: PathBuf,
    pub plot_path: PathBuf,
}

impl fmt::Display for RunReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = &self.metrics;
        writeln!(
            f,
            "{}: rotor {} ({} blades), Δt = {} s to {} s",
            self.name, self.rotor, self.blades, self.dt_s, self.t_end_s
        )?;
        writeln!(
            f,
            "  tip_down_pct_r        {:9.3}  at {:.3} s (blade {})",
            m.tip_down_pct_r, m.tip_down_time_s, m.worst_blade
        )?;
        writeln!(
            f,
            "  tip_up_pct_r          {:9.3}  at {:.3} s",
            m.tip_up_pct_r, m.tip_up_time_s
        )?;
        writeln!(
            f,
            "  flap_angle_max_deg    {:9.3}   (min {:.3})",
            m.flap_angle_max_deg, m.flap_angle_min_deg
        )?;
        writeln!(f, "  lag_angle_max_deg     {:9.3}", m.lag_angle_max_deg)?;
        writeln!(f, "  flap_link_force_max_n {:9.3}", m.flap_link_force_max_n)?;
        writeln!(
            f,
            "  stop_impacts          {:9}   (deepest {:.3e} m)",
            m.stop_impacts, m.stop_penetration_max_m
        )?;
        writeln!(f, "  tunnel_strike         {:>9}", m.tunnel_strike)?;
        writeln!(
            f,
            "  {} steps, {} Newton iterations, {} halvings, {:.2} s",
            self.statistics.steps,
            self.statistics.newton_iterations,
            self.statistics.halvings,
            self.wall_time_s
        )?;
        writeln!(f, "  history: {}", self.history_path.display())?;
        write!(f, "  plots:   {}", self.plot_path.display())
    }
}

/// Fig. 9.14's four histories, one line per blade.
pub fn plot_histories(path: &Path, title: &str, blades: &[BladeRun]) -> Result<()> {
    let times: Vec<Vec<f64>> = blades
        .iter()
        .map(|b| b.samples.iter().map(|s| s.time_s).collect())
        .collect();
    let quantity = |get: fn(&BladeSample) -> f64| -> Vec<Vec<f64>> {
        blades
            .iter()
            .map(|b| b.samples.iter().map(get).collect())
            .collect()
    };
    let panels_data = [
        ("tip deflection [%R]", quantity(|s| s.tip_total_pct_r)),
        ("flap hinge angle [deg]", quantity(|s| s.flap_angle_deg)),
        ("lead-lag hinge angle [deg]", quantity(|s| s.lag_angle_deg)),
        ("flap-link force [N]", quantity(|s| s.flap_link_force_n)),
    ];
    let labels: Vec<String> = (0..blades.len()).map(|b| format!("blade {b}")).collect();
    let panels: Vec<Panel> = panels_data
        .iter()
        .map(|(y_label, values)| Panel {
            y_label,
            series: values
                .iter()
                .zip(times.iter())
                .zip(labels.iter())
                .map(|((v, t), label)| Series {
                    label,
                    x: t,
                    values: v,
                })
                .collect(),
        })
        .collect();
    history_plot(path, title, &panels)
}

pub fn run(file: &Path, out: Option<&Path>) -> Result<RunReport> {
    let case = Case::load(file)?;
    let dir = out.map_or_else(|| Path::new("results").join(&case.name), Path::to_path_buf);
    crate::output::lock::check_writable(&dir)?;
    let started = std::time::Instant::now();
    let total = (case.steps() * case.rotor.blades) as u64;
    let progress = indicatif::ProgressBar::new(total).with_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{bar:30}] {pos}/{len} blade-steps, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let run = case.run(&|| progress.inc(1))?;
    progress.finish_and_clear();
    let history_path = dir.join("history.parquet");
    let histories: Vec<BladeHistory> = run
        .blades
        .iter()
        .enumerate()
        .map(|(blade, b)| BladeHistory {
            case_index: 0,
            blade,
            samples: &b.samples,
        })
        .collect();
    write_histories(&history_path, &histories)?;
    let plot_path = dir.join("histories.png");
    plot_histories(&plot_path, &case.name, &run.blades)?;
    let statistics = run
        .blades
        .iter()
        .fold(StepStatistics::default(), |a, b| StepStatistics {
            steps: a.steps + b.statistics.steps,
            newton_iterations: a.newton_iterations + b.statistics.newton_iterations,
            halvings: a.halvings + b.statistics.halvings,
        });
    Ok(RunReport {
        name: case.name.clone(),
        rotor: case.rotor.name.clone(),
        blades: case.rotor.blades,
        dt_s: case.dt_s,
        t_end_s: case.t_end_s,
        metrics: run.metrics,
        statistics,
        wall_time_s: started.elapsed().as_secs_f64(),
        history_path,
        plot_path,
    })
}
