//! Query strings (`a=1&b=x%20y`) as the browser's `URLSearchParams` writes
//! them: `+` is a space, `%XX` a byte, the result must be UTF-8.

/// A bad query string: the field it concerns and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QueryError {
    /// The parameter's name (or `query` when no name can be read).
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

/// Decodes `%XX` escapes and `+`; `None` for a bad escape or bytes that
/// are not UTF-8.
pub fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b'%' => {
                let hex = |c: u8| (c as char).to_digit(16);
                let hi = hex(*b.get(i + 1)?)?;
                let lo = hex(*b.get(i + 2)?)?;
                // Both digits are < 16, so the byte is < 256.
                out.push((hi * 16 + lo) as u8);
                i += 3;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// The parameters of a query string, each name at most once and each one
/// of `allowed`.
///
/// # Errors
/// A [`QueryError`] naming the parameter that is malformed, repeated or
/// unknown.
pub fn parse(q: &str, allowed: &[&str]) -> Result<Vec<(String, String)>, QueryError> {
    let mut out: Vec<(String, String)> = Vec::new();
    for part in q.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = part.split_once('=').unwrap_or((part, ""));
        let bad = |field: &str, reason: String| QueryError {
            field: field.to_string(),
            reason,
        };
        let name = percent_decode(k).ok_or_else(|| {
            bad(
                "query",
                "a parameter name is not valid percent-encoded UTF-8".into(),
            )
        })?;
        if !allowed.contains(&name.as_str()) {
            let shown: String = name.chars().take(40).collect();
            return Err(bad(
                &shown,
                format!(
                    "unknown parameter (expected {})",
                    if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        allowed.join(", ")
                    }
                ),
            ));
        }
        let value = percent_decode(v)
            .ok_or_else(|| bad(&name, "not valid percent-encoded UTF-8".into()))?;
        if out.iter().any(|(n, _)| *n == name) {
            return Err(bad(&name, "given more than once".into()));
        }
        out.push((name, value));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_as_url_search_params_encodes() {
        assert_eq!(
            percent_decode("a+b%20c%7B%22%C3%A9").as_deref(),
            Some("a b c{\"é")
        );
        assert_eq!(percent_decode("%zz"), None);
        assert_eq!(percent_decode("%4"), None);
        assert_eq!(percent_decode("%ff"), None); // not UTF-8
    }

    #[test]
    fn names_the_bad_field() {
        let ok = parse("light=1,2,3&size=64", &["light", "size"]).unwrap();
        assert_eq!(ok[0], ("light".into(), "1,2,3".into()));
        assert_eq!(parse("x=1", &["light"]).unwrap_err().field, "x");
        assert_eq!(
            parse("light=1&light=2", &["light"]).unwrap_err().field,
            "light"
        );
        assert_eq!(parse("light=%g0", &["light"]).unwrap_err().field, "light");
    }
}
