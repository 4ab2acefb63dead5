//! Timing gates: from a `gate_s_m` column, or a file of their own
//! (`gate_s_m,t_s`), down the chute in time.

use super::import::{Gate, ImportError, Row};
use super::table::{number, split};

/// Gates from the `gate_s_m` column: each at its row's time, in order along
/// the chute.
pub(super) fn gates_of(rows: &[Row]) -> Result<Vec<Gate>, ImportError> {
    let mut gates: Vec<Gate> = Vec::new();
    for r in rows {
        if let Some(s) = r.gate {
            if let Some(prev) = gates.last()
                && s <= prev.s_m
            {
                return Err(ImportError::at(
                    r.line,
                    Some("gate_s_m"),
                    format!(
                        "gate at {s} m is not beyond the previous gate at {} m",
                        prev.s_m
                    ),
                ));
            }
            if s < 0.0 {
                return Err(ImportError::at(
                    r.line,
                    Some("gate_s_m"),
                    format!("{s} m is before the start of the chute"),
                ));
            }
            gates.push(Gate { s_m: s, t_s: r.t });
        }
    }
    Ok(gates)
}

/// Reads timing gates from a file of their own: `gate_s_m,t_s` (either
/// order), the logger's clock.
pub fn read_gates(text: &str) -> Result<Vec<Gate>, ImportError> {
    let table = split(text)?;
    let (hl, names) = &table.header;
    let find = |want: &str| names.iter().position(|n| n == want);
    let (Some(is), Some(it)) = (find("gate_s_m"), find("t_s")) else {
        return Err(ImportError::at(
            *hl,
            None,
            format!(
                "a gates file has the header gate_s_m,t_s, not \"{}\"",
                names.join(",")
            ),
        ));
    };
    let mut gates: Vec<Gate> = Vec::new();
    for (line, f) in &table.rows {
        if f.len() != names.len() {
            return Err(ImportError::at(
                *line,
                None,
                format!("{} fields, but the header has {}", f.len(), names.len()),
            ));
        }
        let need = |i: usize| {
            number(&f[i], table.decimal_comma, *line, &names[i])?
                .ok_or_else(|| ImportError::at(*line, Some(&names[i]), "is empty"))
        };
        let g = Gate {
            s_m: need(is)?,
            t_s: need(it)?,
        };
        if let Some(p) = gates.last()
            && (g.s_m <= p.s_m || g.t_s <= p.t_s)
        {
            return Err(ImportError::at(
                *line,
                None,
                format!(
                    "gate at {} m, {} s does not follow the previous one ({} m, {} s): gates go down the chute in time",
                    g.s_m, g.t_s, p.s_m, p.t_s
                ),
            ));
        }
        gates.push(g);
    }
    if gates.is_empty() {
        return Err(ImportError::whole("the gates file holds no gate"));
    }
    Ok(gates)
}
