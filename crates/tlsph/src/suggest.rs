//! "Did you mean": the closest allowed key or value for a misspelt one.
//!
//! The allowed names come from the schema itself: serde's derived deserializers list them in
//! their `unknown field` / `unknown variant` errors (`expected one of `a`, `b``), so a key
//! added to any schema struct or enum is suggested without a hand-kept list. The distance is
//! the optimal-string-alignment edit distance (Levenshtein plus adjacent transpositions).

/// What serde rejected: an unknown table key or an unknown enum value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unknown {
    /// `true` for a key (`unknown field`), `false` for a value (`unknown variant`).
    pub is_key: bool,
    /// The name that was given.
    pub given: String,
    /// The names allowed at that place of the schema.
    pub allowed: Vec<String>,
}

/// Reads serde's `unknown field `x`, expected one of `a`, `b`` (or `unknown variant`).
pub fn parse_unknown(message: &str) -> Option<Unknown> {
    let (is_key, rest) = if let Some(r) = message.strip_prefix("unknown field ") {
        (true, r)
    } else if let Some(r) = message.strip_prefix("unknown variant ") {
        (false, r)
    } else {
        return None;
    };
    let rest = rest.strip_prefix('`')?;
    let (given, tail) = rest.split_once("`, ")?;
    let allowed = tail
        .split('`')
        .skip(1)
        .step_by(2)
        .map(String::from)
        .collect();
    Some(Unknown {
        is_key,
        given: given.to_string(),
        allowed,
    })
}

/// Optimal-string-alignment distance between `a` and `b` (in characters).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}

/// The allowed name closest to `given`, if it is close enough to be a likely misspelling
/// (at most a third of the longer name's characters, and at least one, differ), or if one
/// name contains the other (`spall` for `spall_strength`).
pub fn closest<'a>(given: &str, allowed: &'a [String]) -> Option<&'a str> {
    let lower = given.to_lowercase();
    allowed
        .iter()
        .map(|a| {
            let distance = edit_distance(&lower, &a.to_lowercase());
            let limit = (lower.chars().count().max(a.chars().count()) / 3).max(1);
            let contains = lower.len() >= 3 && (a.contains(&lower) || lower.contains(a.as_str()));
            (a, distance, distance <= limit || contains)
        })
        .filter(|(_, _, near)| *near)
        .min_by_key(|(_, distance, _)| *distance)
        .map(|(a, _, _)| a.as_str())
}

/// Rewrites serde's message for an unknown key or value with a suggestion and the allowed
/// names; other messages are returned unchanged.
pub fn explain(message: &str) -> String {
    let Some(u) = parse_unknown(message) else {
        return message.to_string();
    };
    let what = if u.is_key { "key" } else { "value" };
    let list = u
        .allowed
        .iter()
        .map(|a| format!("`{a}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let allowed = if u.allowed.is_empty() {
        String::from("none is allowed here")
    } else {
        format!("allowed: {list}")
    };
    match closest(&u.given, &u.allowed) {
        Some(best) => format!(
            "unknown {what} `{}`; did you mean `{best}`? ({allowed})",
            u.given
        ),
        None => format!("unknown {what} `{}` ({allowed})", u.given),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_edits_and_transpositions() {
        assert_eq!(edit_distance("spacing", "spacing"), 0);
        assert_eq!(edit_distance("spacng", "spacing"), 1);
        assert_eq!(edit_distance("spcaing", "spacing"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn reads_serde_messages_and_suggests() {
        let m = "unknown field `spacng`, expected one of `spacing`, `smoothing_ratio`, `kernel`";
        let u = parse_unknown(m).unwrap();
        assert!(u.is_key);
        assert_eq!(u.given, "spacng");
        assert_eq!(u.allowed, ["spacing", "smoothing_ratio", "kernel"]);
        assert!(explain(m).contains("did you mean `spacing`?"));
        let two = "unknown variant `cubic`, expected `cubic_spline` or `wendland_c2`";
        assert!(explain(two).contains("unknown value `cubic`; did you mean `cubic_spline`?"));
        let far = "unknown field `zzzzzz`, expected `end` or `cfl`";
        assert!(!explain(far).contains("did you mean"));
        assert!(explain(far).contains("allowed: `end`, `cfl`"));
        assert_eq!(explain("missing field `c0`"), "missing field `c0`");
    }
}
