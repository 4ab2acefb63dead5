//! A logger's CSV as lines of fields: comma, tab or semicolon separated
//! (a semicolon file with decimal commas), quotes trimmed, blank and `#`
//! lines skipped, every line numbered as in the file.

use super::import::ImportError;

/// A CSV split into lines of fields: the header's line number and fields,
/// then every data line's.
pub(super) struct Table {
    pub header: (usize, Vec<String>),
    pub rows: Vec<(usize, Vec<String>)>,
    /// `;`-separated exports write decimal commas.
    pub decimal_comma: bool,
}

pub(super) fn split(text: &str) -> Result<Table, ImportError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err(ImportError::whole(
            "the file holds no header and no data: expected a header line such as t_s,ax_g,ay_g,az_g",
        ));
    };
    let sep = if header.contains('\t') {
        '\t'
    } else if header.contains(';') {
        ';'
    } else {
        ','
    };
    let fields = |l: &str| -> Vec<String> {
        l.split(sep)
            .map(|f| f.trim().trim_matches('"').trim().to_string())
            .collect()
    };
    Ok(Table {
        header: (hl, fields(header)),
        rows: lines.map(|(n, l)| (n, fields(l))).collect(),
        decimal_comma: sep == ';',
    })
}

/// A field as a number (`None` when empty), or an error naming it.
pub(super) fn number(
    s: &str,
    decimal_comma: bool,
    line: usize,
    column: &str,
) -> Result<Option<f64>, ImportError> {
    if s.is_empty() {
        return Ok(None);
    }
    let owned;
    let s = if decimal_comma {
        owned = s.replace(',', ".");
        owned.as_str()
    } else {
        s
    };
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Some(x)),
        _ => Err(ImportError::at(
            line,
            Some(column),
            format!("\"{s}\" is not a number"),
        )),
    }
}
