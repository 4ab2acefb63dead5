//! Lists of values in a check's options: a number, an array of numbers, or a
//! range `{"from": a, "to": b, "step": h}` / `{"from": a, "to": b, "count": n}`
//! (both ends included); and closed ranges `{"from": a, "to": b}` to sample.

use super::population::Range;
use crate::input::{Num, Reader, index, join, type_name};
use serde_json::Value;

/// Reads a value list at `path`, every value checked against `rule`.
pub fn values(r: &mut Reader, v: &Value, path: &str, rule: Num, max: usize) -> Option<Vec<f64>> {
    match v {
        Value::Number(_) => r.num_value(v, path, rule).map(|x| vec![x]),
        Value::Array(items) => {
            if items.is_empty() || items.len() > max {
                r.error(path, format!("needs 1 to {max} values"));
                return None;
            }
            let mut out = Vec::with_capacity(items.len());
            for (i, item) in items.iter().enumerate() {
                let p = index(path, i);
                if item.is_null() {
                    r.error(&p, "must be a number, got null");
                } else if let Some(x) = r.num_value(item, &p, rule) {
                    out.push(x);
                }
            }
            (out.len() == items.len()).then_some(out)
        }
        Value::Object(obj) => {
            r.deny_unknown(obj, path, &["from", "to", "step", "count"]);
            let from = r.num(obj, path, "from", rule);
            let to = r.num(obj, path, "to", rule);
            let step = r.opt_num(obj, path, "step", Num::Positive { max: f64::MAX });
            let count = r.opt_num(
                obj,
                path,
                "count",
                Num::Range {
                    min: 1.0,
                    max: max as f64,
                },
            );
            let (from, to) = (from?, to?);
            if to < from {
                r.error(join(path, "to"), format!("must not be below from ({from})"));
                return None;
            }
            let n = match (step, count) {
                (Some(_), Some(_)) | (None, None) => {
                    r.error(path, "give exactly one of `step` or `count`");
                    return None;
                }
                (Some(h), None) => {
                    // Both ends included; a step that does not divide the span
                    // stops at the last value below `to`.
                    let n = ((to - from) / h + 1e-9).floor() + 1.0;
                    if n > max as f64 {
                        r.error(join(path, "step"), format!("makes {n} values, over {max}"));
                        return None;
                    }
                    return Some((0..n as usize).map(|k| from + h * k as f64).collect());
                }
                (None, Some(c)) if c.fract() != 0.0 => {
                    r.error(join(path, "count"), "must be a whole number");
                    return None;
                }
                (None, Some(c)) => c as usize,
            };
            if n == 1 {
                return Some(vec![from]);
            }
            Some(
                (0..n)
                    .map(|k| from + (to - from) * k as f64 / (n - 1) as f64)
                    .collect(),
            )
        }
        other => {
            r.error(
                path,
                format!(
                    "must be a number, an array of numbers or {{\"from\", \"to\", \"step\"}}, got {}",
                    type_name(other)
                ),
            );
            None
        }
    }
}

/// Reads `{"from": a, "to": b}` (or `[a, b]`) at `path`, both checked against `rule`.
pub fn range(r: &mut Reader, v: &Value, path: &str, rule: Num) -> Option<Range> {
    let (from, to) = match v {
        Value::Object(obj) => {
            r.deny_unknown(obj, path, &["from", "to"]);
            (r.num(obj, path, "from", rule), r.num(obj, path, "to", rule))
        }
        Value::Array(a) if a.len() == 2 => (
            r.num_value(&a[0], &index(path, 0), rule),
            r.num_value(&a[1], &index(path, 1), rule),
        ),
        other => {
            r.error(
                path,
                format!(
                    "must be {{\"from\": a, \"to\": b}}, got {}",
                    type_name(other)
                ),
            );
            return None;
        }
    };
    let (from, to) = (from?, to?);
    if to < from {
        r.error(
            path,
            format!("`to` ({to}) must not be below `from` ({from})"),
        );
        return None;
    }
    Some(Range { from, to })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn read(v: Value) -> Result<Vec<f64>, String> {
        let mut r = Reader::new();
        let out = values(&mut r, &v, "friction", Num::NonNegative { max: 2.0 }, 100);
        r.finish(()).map_err(|e| e.to_string())?;
        out.ok_or_else(|| "none".into())
    }

    #[test]
    fn lists_ranges_and_counts() {
        assert_eq!(read(json!(0.1)).unwrap(), [0.1]);
        assert_eq!(read(json!([0.05, 0.12])).unwrap(), [0.05, 0.12]);
        assert_eq!(
            read(json!({"from": 0.0, "to": 1.0, "step": 0.25})).unwrap(),
            [0.0, 0.25, 0.5, 0.75, 1.0]
        );
        assert_eq!(
            read(json!({"from": 0.0, "to": 1.0, "count": 3})).unwrap(),
            [0.0, 0.5, 1.0]
        );
    }

    #[test]
    fn errors_name_the_element() {
        let e = read(json!([0.05, -1])).unwrap_err();
        assert!(e.starts_with("friction[1]:"), "{e}");
        let e = read(json!({"from": 1.0, "to": 0.5, "step": 0.1})).unwrap_err();
        assert!(e.starts_with("friction.to:"), "{e}");
        let e = read(json!({"from": 0.0, "to": 1.0, "step": 1e-6})).unwrap_err();
        assert!(e.contains("over 100"), "{e}");
    }
}
