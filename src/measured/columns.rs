//! The columns of the two layouts' headers (docs/measured.md, "File
//! layouts"): what each holds, or the first it cannot read.

use super::import::{ImportError, Unit};

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Col {
    Time,
    Acc(usize, Option<Unit>),
    Gyro(usize, f64),
    Speed,
    Gate,
    Ignored,
}

/// The columns of a generic header, or the first it cannot read.
pub(super) fn generic_columns(line: usize, names: &[String]) -> Result<Vec<Col>, ImportError> {
    let known =
        "t_s, ax_g|ax_mps2|ax, ay_.., az_.., speed_mps, wx_rps|wx_dps, wy_.., wz_.., gate_s_m";
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if i == 0 {
                return if n == "t_s" {
                    Ok(Col::Time)
                } else {
                    Err(ImportError::at(
                        line,
                        Some(n),
                        "the first column must be t_s, the time in seconds",
                    ))
                };
            }
            let axis = |c: char| match c {
                'x' => Some(0),
                'y' => Some(1),
                'z' => Some(2),
                _ => None,
            };
            let mut ch = n.chars();
            let (a, b) = (ch.next(), ch.next());
            let rest: String = n.chars().skip(2).collect();
            if let (Some('a'), Some(c)) = (a, b)
                && let Some(k) = axis(c)
            {
                return match rest.as_str() {
                    "" => Ok(Col::Acc(k, None)),
                    "_g" => Ok(Col::Acc(k, Some(Unit::G))),
                    "_mps2" => Ok(Col::Acc(k, Some(Unit::Mps2))),
                    _ => Err(ImportError::at(
                        line,
                        Some(n),
                        format!("unknown unit \"{rest}\"; an acceleration is _g or _mps2"),
                    )),
                };
            }
            if let (Some('w'), Some(c)) = (a, b)
                && let Some(k) = axis(c)
            {
                return match rest.as_str() {
                    "_rps" => Ok(Col::Gyro(k, 1.0)),
                    "_dps" => Ok(Col::Gyro(k, 1f64.to_radians())),
                    _ => Err(ImportError::at(
                        line,
                        Some(n),
                        format!("unknown unit \"{rest}\"; an angular rate is _rps or _dps"),
                    )),
                };
            }
            match n.as_str() {
                "speed_mps" => Ok(Col::Speed),
                "gate_s_m" => Ok(Col::Gate),
                _ => Err(ImportError::at(
                    line,
                    Some(n),
                    format!("unknown column; the generic layout knows {known}"),
                )),
            }
        })
        .collect()
}

/// The columns of a phyphox header.
pub(super) fn phyphox_columns(line: usize, names: &[String]) -> Result<Vec<Col>, ImportError> {
    names
        .iter()
        .map(|n| {
            let lower = n.to_ascii_lowercase();
            let k = |s: &str| match s {
                "x" => Some(0),
                "y" => Some(1),
                "z" => Some(2),
                _ => None,
            };
            if lower == "time (s)" {
                return Ok(Col::Time);
            }
            if lower.starts_with("linear acceleration") {
                return Err(ImportError::at(
                    line,
                    Some(n),
                    "phyphox's linear acceleration has gravity taken out, so it is not what the \
                     rider feels; record with the \"Acceleration with g\" experiment",
                ));
            }
            let parts: Vec<&str> = lower.split_whitespace().collect();
            if let ["acceleration", axis, unit] = parts.as_slice()
                && let Some(i) = k(axis)
            {
                let u = match *unit {
                    "(m/s^2)" => Unit::Mps2,
                    "(g)" => Unit::G,
                    _ => {
                        return Err(ImportError::at(
                            line,
                            Some(n),
                            format!("unknown unit {unit}; expected (m/s^2)"),
                        ));
                    }
                };
                return Ok(Col::Acc(i, Some(u)));
            }
            if let ["gyroscope", axis, unit] = parts.as_slice()
                && let Some(i) = k(axis)
            {
                return match *unit {
                    "(rad/s)" => Ok(Col::Gyro(i, 1.0)),
                    _ => Err(ImportError::at(
                        line,
                        Some(n),
                        format!("unknown unit {unit}; expected (rad/s)"),
                    )),
                };
            }
            // "Absolute acceleration (m/s^2)" and anything else phyphox adds.
            Ok(Col::Ignored)
        })
        .collect()
}
