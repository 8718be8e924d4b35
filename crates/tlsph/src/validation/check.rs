//! One row of a validation report: a measured quantity against its target and tolerance
//! (docs/validation.md), with the verdict and the figure that shows the run.

/// A measured quantity against its target.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The run the quantity is read from, e.g. `1D no damage, dx = 10 um`.
    pub run: String,
    /// What is measured, e.g. `gauge plateau`.
    pub quantity: String,
    /// The target, with its unit.
    pub target: String,
    /// The tolerance (or the limit), with its unit.
    pub tolerance: String,
    /// The measured value, with its unit.
    pub measured: String,
    /// Whether the measured value meets the target. A non-finite measurement fails.
    pub pass: bool,
    /// File name of the figure that shows the run (in the report's directory), if any.
    pub figure: Option<String>,
}

/// A measured value with four significant digits (scientific below 1e-3).
fn number(v: f64) -> String {
    let magnitude = v.abs();
    if !v.is_finite() || magnitude == 0.0 {
        return format!("{v}");
    }
    if magnitude < 1e-3 {
        return format!("{v:.2e}");
    }
    let decimals = (3 - magnitude.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A target or tolerance as written: [`number`] without trailing zeros.
fn stated(v: f64) -> String {
    let s = number(v);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn with_unit(v: &str, unit: &str) -> String {
    if unit.is_empty() {
        v.to_string()
    } else {
        format!("{v} {unit}")
    }
}

impl Check {
    fn new(run: &str, quantity: &str) -> Check {
        Check {
            run: run.to_string(),
            quantity: quantity.to_string(),
            target: String::new(),
            tolerance: String::new(),
            measured: String::new(),
            pass: false,
            figure: None,
        }
    }

    /// `measured` within `rel` (a fraction) of `target`.
    pub fn relative(
        run: &str,
        quantity: &str,
        measured: f64,
        target: f64,
        rel: f64,
        unit: &str,
    ) -> Check {
        Check {
            target: with_unit(&stated(target), unit),
            tolerance: format!("+-{} %", stated(rel * 100.0)),
            measured: with_unit(&number(measured), unit),
            pass: (measured - target).abs() <= rel * target.abs(),
            ..Check::new(run, quantity)
        }
    }

    /// `measured` within `abs` of `target` (both in `unit`).
    pub fn absolute(
        run: &str,
        quantity: &str,
        measured: f64,
        target: f64,
        abs: f64,
        unit: &str,
    ) -> Check {
        Check {
            target: with_unit(&stated(target), unit),
            tolerance: with_unit(&format!("+-{}", stated(abs)), unit),
            measured: with_unit(&number(measured), unit),
            pass: (measured - target).abs() <= abs,
            ..Check::new(run, quantity)
        }
    }

    /// `measured` strictly below `limit`; `target` names what is wanted (e.g. `conserved`).
    pub fn below(
        run: &str,
        quantity: &str,
        measured: f64,
        limit: f64,
        target: &str,
        unit: &str,
    ) -> Check {
        Check {
            target: target.to_string(),
            tolerance: with_unit(&format!("< {}", stated(limit)), unit),
            measured: with_unit(&number(measured), unit),
            pass: measured < limit,
            ..Check::new(run, quantity)
        }
    }

    /// `measured` at least `limit`.
    pub fn at_least(
        run: &str,
        quantity: &str,
        measured: f64,
        limit: f64,
        target: &str,
        unit: &str,
    ) -> Check {
        Check {
            target: target.to_string(),
            tolerance: with_unit(&format!(">= {}", stated(limit)), unit),
            measured: with_unit(&number(measured), unit),
            pass: measured >= limit,
            ..Check::new(run, quantity)
        }
    }

    /// `measured` in `[lo, hi]`.
    pub fn range(
        run: &str,
        quantity: &str,
        measured: f64,
        lo: f64,
        hi: f64,
        target: &str,
        unit: &str,
    ) -> Check {
        Check {
            target: target.to_string(),
            tolerance: with_unit(&format!("{} to {}", stated(lo), stated(hi)), unit),
            measured: with_unit(&number(measured), unit),
            pass: (lo..=hi).contains(&measured),
            ..Check::new(run, quantity)
        }
    }

    /// A count at most `limit`.
    pub fn count_at_most(run: &str, quantity: &str, measured: usize, limit: usize) -> Check {
        Check {
            target: format!("at most {limit}"),
            tolerance: "exact".into(),
            measured: measured.to_string(),
            pass: measured <= limit,
            ..Check::new(run, quantity)
        }
    }

    /// A count equal to `target`.
    pub fn count_exactly(run: &str, quantity: &str, measured: usize, target: usize) -> Check {
        Check {
            target: target.to_string(),
            tolerance: "exact".into(),
            measured: measured.to_string(),
            pass: measured == target,
            ..Check::new(run, quantity)
        }
    }

    /// A stated property: `target` and `tolerance` in words, what was seen in `measured`.
    pub fn holds(
        run: &str,
        quantity: &str,
        target: &str,
        tolerance: &str,
        measured: String,
        pass: bool,
    ) -> Check {
        Check {
            target: target.to_string(),
            tolerance: tolerance.to_string(),
            measured,
            pass,
            ..Check::new(run, quantity)
        }
    }

    /// The check with the figure of its run.
    pub fn with_figure(mut self, figure: Option<&str>) -> Check {
        self.figure = figure.map(str::to_string);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_and_non_finite_values() {
        assert!(Check::relative("r", "q", 5.70, 5.693, 0.015, "GPa").pass);
        assert!(!Check::relative("r", "q", 5.80, 5.693, 0.015, "GPa").pass);
        assert!(!Check::relative("r", "q", f64::NAN, 5.693, 0.015, "GPa").pass);
        assert!(Check::absolute("r", "q", 1.23, 1.211, 0.03, "us").pass);
        assert!(!Check::below("r", "q", f64::NAN, 0.02, "small", "dx").pass);
        assert!(!Check::range("r", "q", f64::NAN, 0.0, 1.0, "in", "").pass);
        assert!(Check::count_at_most("r", "q", 2, 2).pass);
        let c = Check::relative("r", "q", 5.7123, 5.693, 0.015, "GPa");
        assert_eq!(
            (c.target.as_str(), c.tolerance.as_str(), c.measured.as_str()),
            ("5.693 GPa", "+-1.5 %", "5.712 GPa")
        );
    }
}
