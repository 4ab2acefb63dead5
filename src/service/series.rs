//! The stored series (JSON, struct of arrays) thinned to a chute-length step
//! and written as JSON or CSV, columns in the result document's order.

use serde_json::{Map, Value};
use std::fmt::Write;

/// The result document's column order; other columns follow, sorted.
pub const COLUMN_ORDER: &[&str] = &[
    "t_s",
    "s_m",
    "x_m",
    "y_m",
    "z_m",
    "speed_mps",
    "g",
    "g_filtered",
    "contacts",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "wall_angle_deg",
    "body_tilt_deg",
    "gx",
    "gy",
    "gz",
    "water_speed_mps",
    "water_depth_m",
    "water_angle_deg",
    "energy_kinetic_j",
    "energy_potential_j",
    "loss_air_j",
    "loss_water_j",
    "loss_friction_j",
    "jerk_g_per_s",
];

/// Named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns(pub Vec<(String, Vec<Value>)>);

impl Columns {
    /// Reads a stored series: an object of equally long arrays.
    pub fn parse(json: &str) -> Result<Columns, String> {
        let mut map: Map<String, Value> =
            serde_json::from_str(json).map_err(|e| format!("stored series: {e}"))?;
        let mut names: Vec<String> = COLUMN_ORDER
            .iter()
            .filter(|n| map.contains_key(**n))
            .map(|n| n.to_string())
            .collect();
        let mut rest: Vec<String> = map
            .keys()
            .filter(|k| !COLUMN_ORDER.contains(&k.as_str()))
            .cloned()
            .collect();
        rest.sort();
        names.extend(rest);
        let mut cols = Vec::with_capacity(names.len());
        for name in names {
            match map.remove(&name) {
                Some(Value::Array(v)) => cols.push((name, v)),
                _ => return Err(format!("stored series: column {name} is not an array")),
            }
        }
        let n = cols.first().map_or(0, |c| c.1.len());
        if cols.iter().any(|c| c.1.len() != n) {
            return Err("stored series: columns differ in length".into());
        }
        Ok(Columns(cols))
    }

    pub fn len(&self) -> usize {
        self.0.first().map_or(0, |c| c.1.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn column(&self, name: &str) -> Option<&[Value]> {
        self.0.iter().find(|c| c.0 == name).map(|c| c.1.as_slice())
    }

    /// The samples at least `step_m` of chute length apart (by `s_m`, either
    /// way along the chute), always with the first and the last.
    #[must_use]
    pub fn thinned(&self, step_m: f64) -> Columns {
        let Some(s) = self.column("s_m") else {
            return self.clone();
        };
        let n = s.len();
        let mut keep = Vec::new();
        let mut last: Option<f64> = None;
        for (i, v) in s.iter().enumerate() {
            let x = v.as_f64();
            let far = match (last, x) {
                (None, _) => true,
                (Some(l), Some(x)) => (x - l).abs() >= step_m,
                (Some(_), None) => false,
            };
            if far || i + 1 == n {
                keep.push(i);
                if x.is_some() {
                    last = x;
                }
            }
        }
        Columns(
            self.0
                .iter()
                .map(|(name, v)| (name.clone(), keep.iter().map(|&i| v[i].clone()).collect()))
                .collect(),
        )
    }

    /// JSON in column order.
    pub fn to_json(&self) -> String {
        let mut out = String::from("{");
        for (k, (name, v)) in self.0.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let _ = write!(
                out,
                "{}:{}",
                Value::String(name.clone()),
                Value::Array(v.clone())
            );
        }
        out.push('}');
        out
    }

    /// CSV with a header line; a null (non-finite) value is an empty field.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.len() * self.0.len() * 9);
        let names: Vec<&str> = self.0.iter().map(|c| c.0.as_str()).collect();
        out.push_str(&names.join(","));
        out.push('\n');
        for i in 0..self.len() {
            for (k, (_, v)) in self.0.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                match &v[i] {
                    Value::Null => {}
                    x => {
                        let _ = write!(out, "{x}");
                    }
                }
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STORED: &str = r#"{"t_s":[0,0.01,0.02,0.03,0.04],"s_m":[0,0.3,0.6,0.9,1.0],
        "g":[1,1.1,null,1.3,1.4],"contacts":[3,3,2,3,3],"extra":[1,2,3,4,5]}"#;

    #[test]
    fn keeps_the_contract_order_then_the_rest() -> Result<(), String> {
        let c = Columns::parse(STORED)?;
        let names: Vec<&str> = c.0.iter().map(|x| x.0.as_str()).collect();
        assert_eq!(names, ["t_s", "s_m", "g", "contacts", "extra"]);
        assert!(
            c.to_csv()
                .starts_with("t_s,s_m,g,contacts,extra\n0,0,1,3,1\n")
        );
        assert!(c.to_csv().contains("\n0.02,0.6,,2,3\n"), "null is empty");
        Ok(())
    }

    #[test]
    fn thinning_keeps_first_last_and_the_step() -> Result<(), String> {
        let c = Columns::parse(STORED)?.thinned(0.5);
        assert_eq!(
            c.column("s_m"),
            Some(&[0.into(), 0.6.into(), 1.0.into()][..])
        );
        assert_eq!(c.len(), 3);
        assert!(c.to_json().starts_with("{\"t_s\":[0,0.02,0.04],\"s_m\""));
        Ok(())
    }

    #[test]
    fn ragged_columns_are_refused() {
        assert!(Columns::parse(r#"{"t_s":[0,1],"s_m":[0]}"#).is_err());
        assert!(Columns::parse(r#"{"t_s":3}"#).is_err());
    }
}
