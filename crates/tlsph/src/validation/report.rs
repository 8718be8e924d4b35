//! The files of a validation: `report.md` and `report.html` (one row per check: the run, the
//! quantity, target, tolerance, measured value, pass or fail and the figure of the run) and
//! the figures, PNG overlays of the runs' gauge traces against the targets or the 1D trace
//! (drawn with [`crate::output::plot`]).

use super::check::Check;
use super::suite::Report;
use crate::error::{Error, Result};
use crate::output::plot::plot_lines_noted;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The Markdown report's file name.
pub const REPORT_MD: &str = "report.md";
/// The HTML report's file name.
pub const REPORT_HTML: &str = "report.html";

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// The one-line summary: how many checks passed, of how many, in which mode.
pub fn summary(report: &Report) -> String {
    let n = report.checks.len();
    let failed = report.failed();
    let wall: f64 = report.runs.iter().map(|r| r.wall_s).sum();
    let verdict = if failed == 0 { "PASS" } else { "FAIL" };
    format!(
        "validation ({}): {verdict}: {} of {n} checks passed, {failed} failed, {} runs in {wall:.0} s",
        report.mode.name(),
        n - failed,
        report.runs.len()
    )
}

/// The command line that writes `report`.
pub fn command(report: &Report) -> String {
    let mut c = String::from("tlsph validate");
    if report.mode == super::Mode::Quick {
        c.push_str(" --quick");
    }
    for g in &report.groups {
        c.push_str(" --only ");
        c.push_str(g.name());
    }
    c
}

/// `|` and line breaks would break a Markdown table cell.
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn verdict(c: &Check) -> &'static str {
    if c.pass {
        "pass"
    } else {
        "FAIL"
    }
}

/// The Markdown report; figures are named relative to the report, under `figures`.
pub fn markdown(report: &Report, figures: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Validation report ({} mode)\n", report.mode.name());
    let _ = writeln!(
        s,
        "Written by `{}`. Targets and tolerances: docs/validation.md.\n",
        command(report)
    );
    let _ = writeln!(s, "{}\n", summary(report));
    let _ = writeln!(
        s,
        "| run | check | target | tolerance | measured | result | figure |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for c in &report.checks {
        let figure = c
            .figure
            .as_ref()
            .map_or(String::new(), |f| format!("[{f}]({figures}{f})"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            md_cell(&c.run),
            md_cell(&c.quantity),
            md_cell(&c.target),
            md_cell(&c.tolerance),
            md_cell(&c.measured),
            verdict(c),
            figure
        );
    }
    let _ = writeln!(s, "\n## Runs\n\n| run | wall time (s) |\n|---|---|");
    for r in &report.runs {
        let _ = writeln!(s, "| {} | {:.1} |", md_cell(&r.run), r.wall_s);
    }
    let _ = writeln!(s, "\n## Figures\n");
    for f in &report.figures {
        let _ = writeln!(s, "![{}]({figures}{})\n", md_cell(&f.title), f.file);
    }
    s
}

/// The HTML report: the same table, the figures embedded as `<img>`.
pub fn html(report: &Report) -> String {
    let mut s = String::new();
    let title = format!("tlsph validation report ({} mode)", report.mode.name());
    let _ = writeln!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
         <style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #999;padding:0.2em 0.5em;text-align:left}}\
         .pass{{background:#dfd}}.fail{{background:#fdd}}img{{max-width:100%}}</style>\n</head>\n<body>"
    );
    let _ = writeln!(s, "<h1>{title}</h1>");
    let _ = writeln!(
        s,
        "<p>Written by <code>{}</code>. {}. Targets and tolerances: docs/validation.md.</p>",
        html_escape(&command(report)),
        html_escape(&summary(report))
    );
    let _ = writeln!(
        s,
        "<table>\n<tr><th>run</th><th>check</th><th>target</th><th>tolerance</th><th>measured</th><th>result</th><th>figure</th></tr>"
    );
    for c in &report.checks {
        let figure = c.figure.as_ref().map_or(String::new(), |f| {
            let f = html_escape(f);
            format!("<a href=\"#{f}\">{f}</a>")
        });
        let _ = writeln!(
            s,
            "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            if c.pass { "pass" } else { "fail" },
            html_escape(&c.run),
            html_escape(&c.quantity),
            html_escape(&c.target),
            html_escape(&c.tolerance),
            html_escape(&c.measured),
            verdict(c),
            figure
        );
    }
    let _ = writeln!(
        s,
        "</table>\n<h2>Runs</h2>\n<table>\n<tr><th>run</th><th>wall time (s)</th></tr>"
    );
    for r in &report.runs {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{:.1}</td></tr>",
            html_escape(&r.run),
            r.wall_s
        );
    }
    let _ = writeln!(s, "</table>\n<h2>Figures</h2>");
    for f in &report.figures {
        let file = html_escape(&f.file);
        let _ = writeln!(
            s,
            "<figure id=\"{file}\"><img src=\"{file}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
            html_escape(&f.title),
            html_escape(&f.title)
        );
    }
    let _ = writeln!(s, "</body>\n</html>");
    s
}

/// Writes the figures, `report.md` and `report.html` into `dir` (created if missing) and
/// returns the paths written.
///
/// # Errors
///
/// The directory or a file cannot be written; a figure cannot be drawn.
pub fn write(report: &Report, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    for f in &report.figures {
        let path = dir.join(&f.file);
        plot_lines_noted(
            &path,
            &f.title,
            "time [us]",
            "stress [GPa] (compression positive)",
            &f.series,
            &f.notes,
        )
        .map_err(|e| Error::Plot {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        written.push(path);
    }
    let md = dir.join(REPORT_MD);
    write_file(&md, &markdown(report, ""))?;
    written.push(md);
    let html_path = dir.join(REPORT_HTML);
    write_file(&html_path, &html(report))?;
    written.push(html_path);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::super::suite::{Figure, RunTime};
    use super::super::{Check, Mode, Report};
    use super::*;
    use crate::output::plot::{Notes, Series};

    fn report() -> Report {
        let checks = vec![
            Check::relative("1D | run", "plateau", 0.986, 0.984, 0.02, "GPa")
                .with_figure(Some("a.png")),
            Check::below("1D | run", "drift", 1.0, 0.5, "conserved", "%"),
        ];
        Report {
            mode: Mode::Quick,
            groups: vec![super::super::Group::Shock],
            checks,
            figures: vec![Figure {
                file: "a.png".into(),
                title: "a <b>".into(),
                series: vec![Series {
                    label: "trace".into(),
                    x: vec![0.0, 1.0, 2.0],
                    y: vec![0.0, 1.0, 0.5],
                }],
                notes: Notes::default(),
            }],
            runs: vec![RunTime {
                run: "1D".into(),
                wall_s: 1.5,
            }],
        }
    }

    #[test]
    fn one_row_per_check_in_both_reports() {
        let r = report();
        assert_eq!(r.failed(), 1);
        assert_eq!(
            summary(&r),
            "validation (quick): FAIL: 1 of 2 checks passed, 1 failed, 1 runs in 2 s"
        );
        let md = markdown(&r, "figures/");
        assert!(md.contains("`tlsph validate --quick --only shock`"), "{md}");
        let rows: Vec<&str> = md
            .lines()
            .filter(|l| l.starts_with("| 1D \\| run"))
            .collect();
        assert_eq!(rows.len(), 2, "{md}");
        assert!(
            rows[0].ends_with("| pass | [a.png](figures/a.png) |"),
            "{}",
            rows[0]
        );
        assert!(rows[1].ends_with("| FAIL |  |"), "{}", rows[1]);
        assert!(md.contains("![a <b>](figures/a.png)"));
        let html = html(&r);
        assert_eq!(html.matches("<tr class=\"pass\">").count(), 1);
        assert_eq!(html.matches("<tr class=\"fail\">").count(), 1);
        assert!(
            html.contains("<img src=\"a.png\" alt=\"a &lt;b&gt;\">"),
            "{html}"
        );
    }

    #[test]
    fn write_draws_the_figures_next_to_the_reports() {
        let dir = std::env::temp_dir().join(format!("tlsph-report-{}", std::process::id()));
        let written = write(&report(), &dir).unwrap();
        for name in ["a.png", REPORT_MD, REPORT_HTML] {
            assert!(dir.join(name).is_file(), "{name}");
        }
        assert_eq!(written.len(), 3);
        std::fs::remove_dir_all(&dir).ok();
    }
}
