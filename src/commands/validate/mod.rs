//! `bladesail validate [CHAPTER…|all]`: the thesis's checkable statements, chapter by chapter,
//! run on the built-in inputs of `sweeps/` and judged from bladesail's own output.
//!
//! Each statement becomes a row: the thesis's words or number with its table, equation or
//! section, what bladesail gives, and a verdict with its criterion. A chapter writes its table as
//! Markdown and JSON (`chapter-N.md`, `chapter-N.json`) into its folder; several chapters each
//! get a folder under `--out` and one summary beside them.

mod chapter2;
mod chapter4;
mod chapter5;
mod chapter6;
mod chapter7;
mod chapter8;
mod chapter9;
mod froude;

use crate::batch::backend::{BackendChoice, GpuPrecision};
use crate::batch::engine::SweepOptions;
use crate::commands::sweep::SweepOutcome;
use crate::commands::TerminalProgress;
use crate::error::{Error, Result};
use crate::input::case::CASE_SECTIONS;
use crate::input::sweep::Sweep;
use crate::output::atomic::write_atomic;
use crate::output::manifest::{
    read_manifest, remove_tables, CASES_FILE, HISTORIES_FILE, MANIFEST_FILE,
};
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct ValidateOptions {
    /// The repository's `sweeps/` folder (the built-in rotor, cases, sections and beams).
    pub sweeps_dir: PathBuf,
    /// The folder of a single chapter, or the parent of one folder per chapter.
    pub out_dir: PathBuf,
    /// Chapter 9: WOD every 45° instead of every 15°; Chapters 7 and 8: the long grids cut.
    pub quick: bool,
    pub threads: Option<usize>,
    pub show_progress: bool,
    /// A repository's root whose `docs/validation/` tables and README block the run rewrites.
    pub publish: Option<PathBuf>,
}

/// A chapter `validate` knows: its number, what it checks, and the function that runs it.
pub struct Chapter {
    /// The thesis's chapter number.
    pub number: u32,
    /// What the chapter's checks are about, in the table's first line.
    pub subject: &'static str,
    checks: fn(&ValidateOptions) -> Result<ChapterChecks>,
}

/// What a chapter's run gives: its inputs in words and its checks.
struct ChapterChecks {
    grid: String,
    checks: Vec<Check>,
}

impl Chapter {
    /// `chapterN`, as the command line and the folders name it.
    pub fn name(&self) -> String {
        format!("chapter{}", self.number)
    }
}

/// Every chapter, in the thesis's order.
pub const CHAPTERS: [Chapter; 7] = [
    Chapter {
        number: 2,
        subject: "thin-walled active cross-sections (Tables 2.5–2.16, Eqs. 9.2–9.6)",
        checks: chapter2::checks,
    },
    Chapter {
        number: 4,
        subject: "the beam and its time scheme (Tables 4.1, 4.2)",
        checks: chapter4::checks,
    },
    Chapter {
        number: 5,
        subject: "2-D aerodynamics: the quasi-steady fits, the indicial model and \
                  Leishman–Beddoes (Eqs. 5.2–5.27, App. D, Figs. 5.4, 5.6)",
        checks: chapter5::checks,
    },
    Chapter {
        number: 6,
        subject: "the Froude-scaled blade as built (Table 6.2)",
        checks: chapter6::checks,
    },
    Chapter {
        number: 7,
        subject: "the Froude rotor in the wind tunnel (Tables 7.1–7.4)",
        checks: chapter7::checks,
    },
    Chapter {
        number: 8,
        subject: "the Froude rotor on the ship-motion platform (Tables 8.2, 8.5)",
        checks: chapter8::checks,
    },
    Chapter {
        number: 9,
        subject: "blade sailing of the IATR and its active twist (§9.3, App. H)",
        checks: chapter9::checks,
    },
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    NotCheckable,
}

impl Verdict {
    fn word(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
            Verdict::NotCheckable => "not checkable",
        }
    }
}

/// One statement of the thesis and what bladesail makes of it.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub id: String,
    /// The thesis's statement, with its figure, table or section.
    pub thesis: String,
    /// What bladesail gives, with the grid it comes from.
    pub bladesail: String,
    pub verdict: Verdict,
    /// Why, for a verdict other than reproduced; the criterion, for reproduced.
    pub note: String,
}

/// Runs the sweep file `sweep` of a chapter into `results` on the CPU. It resumes what an
/// earlier run of the same grid finished there, and starts afresh over another grid's results
/// (a `--quick` run's, say).
fn run_sweep_file(sweep: &Path, results: &Path, options: &ValidateOptions) -> Result<SweepOutcome> {
    let manifest = results.join(MANIFEST_FILE);
    let same_grid = !manifest.is_file()
        || read_manifest(&manifest)?.sweep_hash == Sweep::load(sweep, &CASE_SECTIONS)?.hash;
    if !same_grid {
        // Gone before the run starts, so that a run killed early cannot leave another grid's
        // rows under this grid's manifest.
        remove_tables(results, &[MANIFEST_FILE, CASES_FILE, HISTORIES_FILE])?;
    }
    crate::commands::sweep::run(
        sweep,
        Some(results),
        same_grid,
        &SweepOptions {
            threads: options.threads,
            backend: BackendChoice::Cpu,
            gpu_precision: GpuPrecision::Auto,
            ..Default::default()
        },
        &TerminalProgress::new(options.show_progress),
    )
}

fn check(id: &str, thesis: &str, bladesail: String, verdict: Verdict, note: &str) -> Check {
    Check {
        id: id.into(),
        thesis: thesis.into(),
        bladesail,
        verdict,
        note: note.into(),
    }
}

/// A statement whose evidence this tool does not have, with why.
fn not_checkable(id: &str, thesis: &str, why: &str) -> Check {
    check(id, thesis, "—".into(), Verdict::NotCheckable, why)
}

/// `check` with what was found about why, where its statement is not reproduced.
fn with_finding(mut check: Check, found: &str) -> Check {
    if check.verdict == Verdict::NotReproduced {
        check.note = format!("{}. Found: {found}", check.note);
    }
    check
}

fn verdict(ok: bool) -> Verdict {
    if ok {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

/// `x` to five significant digits, in fixed notation between 1e-3 and 1e5.
fn significant(x: f64) -> String {
    let magnitude = x.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        format!("{x:.*}", (4.0 - magnitude) as usize)
    } else {
        format!("{x:.4e}")
    }
}

/// A number of the thesis against bladesail's, reproduced within `tolerance` (relative).
fn number_check(id: &str, thesis: &str, reference: f64, ours: f64, tolerance: f64) -> Check {
    let difference = (ours - reference) / reference.abs();
    check(
        id,
        thesis,
        format!("{} ({:+.2} %)", significant(ours), 100.0 * difference),
        verdict(difference.abs() <= tolerance),
        &format!("within {} %", 100.0 * tolerance),
    )
}

/// One chapter's table.
#[derive(Debug, Serialize)]
pub struct ValidationReport {
    pub chapter: String,
    /// The thesis's chapter number.
    pub number: u32,
    pub grid: String,
    pub checks: Vec<Check>,
    pub reproduced: usize,
    pub not_reproduced: usize,
    pub not_checkable: usize,
    pub wall_time_s: f64,
    pub markdown_path: PathBuf,
    pub json_path: PathBuf,
}

impl fmt::Display for ValidationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} ({}), {:.0} s",
            self.chapter, self.grid, self.wall_time_s
        )?;
        for c in &self.checks {
            writeln!(f, "  {:12} {:15} {}", c.id, c.verdict.word(), c.bladesail)?;
        }
        writeln!(
            f,
            "{} reproduced, {} not reproduced, {} not checkable",
            self.reproduced, self.not_reproduced, self.not_checkable
        )?;
        writeln!(f, "table: {}", self.markdown_path.display())?;
        write!(f, "json:  {}", self.json_path.display())
    }
}

/// The chapters of one `validate` command.
#[derive(Debug, Serialize)]
pub struct ValidationRun {
    pub chapters: Vec<ValidationReport>,
    pub reproduced: usize,
    pub not_reproduced: usize,
    pub not_checkable: usize,
    pub wall_time_s: f64,
    /// `summary.md` beside the chapters' folders, when there is more than one chapter.
    pub summary_path: Option<PathBuf>,
    /// The README whose validation block `--publish` rewrote.
    pub published_readme: Option<PathBuf>,
}

impl ValidationRun {
    /// Every checkable statement reproduced.
    pub fn passed(&self) -> bool {
        self.not_reproduced == 0
    }
}

impl fmt::Display for ValidationRun {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for report in &self.chapters {
            writeln!(f, "{report}\n")?;
        }
        write!(
            f,
            "{} chapter(s) in {:.0} s: {} reproduced, {} not reproduced, {} not checkable",
            self.chapters.len(),
            self.wall_time_s,
            self.reproduced,
            self.not_reproduced,
            self.not_checkable
        )?;
        if let Some(path) = &self.summary_path {
            write!(f, "\nsummary: {}", path.display())?;
        }
        if let Some(path) = &self.published_readme {
            write!(f, "\npublished: docs/validation/ and {}", path.display())?;
        }
        Ok(())
    }
}

/// The chapters a command line names: `all`, or names as `chapter9` or `9`, each once, in the
/// thesis's order.
pub fn select(names: &[String]) -> Result<Vec<&'static Chapter>> {
    let known = || {
        CHAPTERS
            .iter()
            .map(Chapter::name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    if names.is_empty() {
        return Err(unknown("no chapter given", &known()));
    }
    let mut chosen = Vec::new();
    for name in names {
        if name == "all" {
            chosen.extend(CHAPTERS.iter());
            continue;
        }
        let number = name.strip_prefix("chapter").unwrap_or(name);
        let chapter = CHAPTERS
            .iter()
            .find(|c| c.number.to_string() == number)
            .ok_or_else(|| unknown(&format!("unknown chapter `{name}`"), &known()))?;
        chosen.push(chapter);
    }
    chosen.sort_by_key(|c| c.number);
    chosen.dedup_by_key(|c| c.number);
    Ok(chosen)
}

fn unknown(what: &str, known: &str) -> Error {
    Error::Input {
        file: PathBuf::from("validate"),
        line: None,
        key: "CHAPTER".into(),
        message: format!("{what}; known: {known}, or all"),
    }
}

/// Runs `chapters`: one alone into `options.out_dir`, several each into its own folder there,
/// with a summary beside them. The tables are written once every chapter has run, so that a
/// failed run leaves no table of this run beside those of an earlier one.
pub fn run(chapters: &[&Chapter], options: &ValidateOptions) -> Result<ValidationRun> {
    let started = Instant::now();
    if let Some(root) = &options.publish {
        if options.quick {
            return Err(Error::Input {
                file: PathBuf::from("validate"),
                line: None,
                key: "--publish".into(),
                message: "the published tables are the full grids': drop --quick".into(),
            });
        }
        // Checked before hours of work, and again when the tables are copied.
        let readme = root.join("README.md");
        let text = std::fs::read_to_string(&readme).map_err(|e| Error::output(&readme, e))?;
        splice_block(&readme, &text, "")?;
    }
    let several = chapters.len() > 1;
    let mut results = Vec::new();
    for chapter in chapters {
        let out_dir = if several {
            options.out_dir.join(chapter.name())
        } else {
            options.out_dir.clone()
        };
        let chapter_options = ValidateOptions {
            out_dir,
            ..options.clone()
        };
        let chapter_started = Instant::now();
        std::fs::create_dir_all(&chapter_options.out_dir)
            .map_err(|e| Error::output(&chapter_options.out_dir, e))?;
        let checks = (chapter.checks)(&chapter_options)?;
        let wall_time_s = chapter_started.elapsed().as_secs_f64();
        results.push((chapter, chapter_options.out_dir, checks, wall_time_s));
    }
    let mut reports = Vec::new();
    for (chapter, out_dir, checks, wall_time_s) in results {
        reports.push(write_chapter(chapter, &out_dir, checks, wall_time_s)?);
    }
    let total = |f: fn(&ValidationReport) -> usize| reports.iter().map(f).sum::<usize>();
    let mut run = ValidationRun {
        reproduced: total(|r| r.reproduced),
        not_reproduced: total(|r| r.not_reproduced),
        not_checkable: total(|r| r.not_checkable),
        wall_time_s: started.elapsed().as_secs_f64(),
        summary_path: None,
        published_readme: None,
        chapters: reports,
    };
    if several {
        let path = options.out_dir.join("summary.md");
        write_atomic(&path, summary_markdown(&run, &options.out_dir).as_bytes())?;
        run.summary_path = Some(path);
    }
    if let Some(root) = &options.publish {
        run.published_readme = Some(publish(&run, root)?);
    }
    Ok(run)
}

/// The lines of the README between which `--publish` writes the chapters' summary.
pub const README_BEGIN: &str = "<!-- written by `bladesail validate --publish .`: begin -->";
pub const README_END: &str = "<!-- written by `bladesail validate --publish .`: end -->";

/// The published table of chapter `number` under `root`, as Markdown (`md`) or JSON.
fn published_table(root: &Path, number: u32, ext: &str) -> PathBuf {
    root.join("docs/validation")
        .join(format!("chapter-{number}-table.{ext}"))
}

/// Copies each chapter's table of `run` to `root/docs/validation/chapter-N-table.{md,json}` and
/// rewrites the README's validation block from every published chapter; the README's path.
fn publish(run: &ValidationRun, root: &Path) -> Result<PathBuf> {
    let readme = root.join("README.md");
    let text = std::fs::read_to_string(&readme).map_err(|e| Error::output(&readme, e))?;
    // Checked before any table is copied, so a README without the block changes nothing.
    splice_block(&readme, &text, "")?;
    for report in &run.chapters {
        let number = report.number;
        let markdown = std::fs::read(&report.markdown_path)
            .map_err(|e| Error::output(&report.markdown_path, e))?;
        write_atomic(&published_table(root, number, "md"), &markdown)?;
        // The published table names its own files, relative to the root, not the run's.
        let json_path = published_table(root, number, "json");
        let mut json = serde_json::to_value(report).map_err(|e| Error::output(&json_path, e))?;
        for (key, ext) in [("markdown_path", "md"), ("json_path", "json")] {
            json[key] = format!("docs/validation/chapter-{number}-table.{ext}").into();
        }
        let text = serde_json::to_string_pretty(&json).map_err(|e| Error::output(&json_path, e))?;
        write_atomic(&json_path, text.as_bytes())?;
    }
    let block = readme_block(root)?;
    write_atomic(&readme, splice_block(&readme, &text, &block)?.as_bytes())?;
    Ok(readme)
}

/// `text` with the lines between [`README_BEGIN`] and [`README_END`] replaced by `block`.
fn splice_block(readme: &Path, text: &str, block: &str) -> Result<String> {
    let missing = || Error::Input {
        file: readme.to_path_buf(),
        line: None,
        key: "--publish".into(),
        message: format!("the README has no block between `{README_BEGIN}` and `{README_END}`"),
    };
    let begin = text.find(README_BEGIN).ok_or_else(missing)? + README_BEGIN.len();
    let end = text[begin..].find(README_END).ok_or_else(missing)? + begin;
    Ok(format!("{}\n{block}{}", &text[..begin], &text[end..]))
}

/// The README's validation block: one row per chapter published under `root/docs/validation/`.
pub fn readme_block(root: &Path) -> Result<String> {
    let mut out = String::from(
        "| chapter | what it checks | reproduced | not reproduced | not checkable | table |\n\
         |---|---|---|---|---|---|\n",
    );
    for chapter in &CHAPTERS {
        let path = published_table(root, chapter.number, "json");
        if !path.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(|e| Error::output(&path, e))?;
        let json: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| Error::output(&path, e))?;
        let count = |key: &str| json[key].as_u64().unwrap_or(0);
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | [docs/validation/chapter-{n}-table.md](docs/validation/chapter-{n}-table.md) |\n",
            chapter.number,
            chapter.subject,
            count("reproduced"),
            count("not_reproduced"),
            count("not_checkable"),
            n = chapter.number
        ));
    }
    Ok(out)
}

/// Counts a chapter's verdicts and writes its table as Markdown and JSON into `out_dir`.
fn write_chapter(
    chapter: &Chapter,
    out_dir: &Path,
    ChapterChecks { grid, checks }: ChapterChecks,
    wall_time_s: f64,
) -> Result<ValidationReport> {
    let count = |v: Verdict| checks.iter().filter(|c| c.verdict == v).count();
    let file = |ext: &str| out_dir.join(format!("chapter-{}.{ext}", chapter.number));
    let report = ValidationReport {
        chapter: chapter.name(),
        number: chapter.number,
        grid,
        reproduced: count(Verdict::Reproduced),
        not_reproduced: count(Verdict::NotReproduced),
        not_checkable: count(Verdict::NotCheckable),
        checks,
        wall_time_s,
        markdown_path: file("md"),
        json_path: file("json"),
    };
    write_atomic(&report.markdown_path, markdown(chapter, &report).as_bytes())?;
    let json =
        serde_json::to_string_pretty(&report).map_err(|e| Error::output(&report.json_path, e))?;
    write_atomic(&report.json_path, json.as_bytes())?;
    Ok(report)
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// A chapter's table as Markdown.
fn markdown(chapter: &Chapter, report: &ValidationReport) -> String {
    let mut out = format!(
        "# Chapter {} statements against bladesail\n\nWritten by `bladesail validate {}`: {}. \
         Grid: {}. {} reproduced, {} not reproduced, {} not checkable.\n\n\
         | id | thesis | bladesail | verdict | criterion or reason |\n|---|---|---|---|---|\n",
        chapter.number,
        chapter.name(),
        chapter.subject,
        report.grid,
        report.reproduced,
        report.not_reproduced,
        report.not_checkable
    );
    for c in &report.checks {
        out.push_str(&format!(
            "| {} | {} | {} | **{}** | {} |\n",
            c.id,
            cell(&c.thesis),
            cell(&c.bladesail),
            c.verdict.word(),
            cell(&c.note)
        ));
    }
    out
}

/// One line per chapter, linking its table (relative to `dir`, where the summary lies).
fn summary_markdown(run: &ValidationRun, dir: &Path) -> String {
    let mut out = String::from(
        "# bladesail against the thesis\n\nWritten by `bladesail validate`.\n\n\
         | chapter | reproduced | not reproduced | not checkable | time, s | table |\n\
         |---|---|---|---|---|---|\n",
    );
    for r in &run.chapters {
        let table = r
            .markdown_path
            .strip_prefix(dir)
            .unwrap_or(&r.markdown_path);
        out.push_str(&format!(
            "| {} | {} | {} | {} | {:.0} | [{}]({}) |\n",
            r.chapter,
            r.reproduced,
            r.not_reproduced,
            r.not_checkable,
            r.wall_time_s,
            table.display(),
            table.display()
        ));
    }
    out.push_str(&format!(
        "\nIn all: {} reproduced, {} not reproduced, {} not checkable, {:.0} s.\n",
        run.reproduced, run.not_reproduced, run.not_checkable, run.wall_time_s
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn readme() -> PathBuf {
        PathBuf::from("README.md")
    }

    #[test]
    fn the_block_between_the_markers_is_replaced_and_the_rest_kept() {
        let text = format!("head\n{README_BEGIN}\nold\nrows\n{README_END}\ntail\n");
        let out = splice_block(&readme(), &text, "new\n").unwrap();
        assert_eq!(
            out,
            format!("head\n{README_BEGIN}\nnew\n{README_END}\ntail\n")
        );
        // Splicing again gives the same text: the block has no memory of the old rows.
        assert_eq!(splice_block(&readme(), &out, "new\n").unwrap(), out);
    }

    #[test]
    fn a_readme_without_both_markers_in_order_is_refused() {
        for text in [
            format!("{README_BEGIN}\nno end\n"),
            format!("{README_END}\nno begin\n"),
            format!("{README_END}\nreversed\n{README_BEGIN}\n"),
        ] {
            let err = splice_block(&readme(), &text, "x").unwrap_err().to_string();
            assert!(err.contains("no block between"), "{err}");
        }
    }
}
