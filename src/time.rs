//! Calendar dates in UTC, both ways, on the proleptic Gregorian calendar
//! (H. Hinnant, "chrono-Compatible Low-Level Date Algorithms",
//! `days_from_civil` and `civil_from_days`): no time zone database is needed
//! for RFC 3339 times, which carry their offset.

/// Days since 1970-01-01 of the date `y`-`m`-`d`.
pub fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// `unix_s` as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn rfc3339(unix_s: i64) -> String {
    let (days, secs) = (unix_s.div_euclid(86_400), unix_s.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs % 3600 / 60,
        secs % 60
    )
}

/// Milliseconds since the Unix epoch of an RFC 3339 date-time
/// (`2026-12-25T08:00:00Z`, `2026-12-25T09:00:00.250+01:00`; `t` or a space
/// for `T` and `z` for `Z`, as RFC 3339 section 5.6 allows). Fractions
/// beyond the millisecond are cut. The error says what is wrong.
pub fn parse_rfc3339_ms(text: &str) -> Result<i64, String> {
    let form = "an RFC 3339 time such as 2026-12-25T08:00:00Z";
    let b = text.as_bytes();
    let digits = |from: usize, n: usize| -> Option<i64> {
        let part = b.get(from..from + n)?;
        part.iter()
            .all(u8::is_ascii_digit)
            .then(|| part.iter().fold(0, |v, d| v * 10 + i64::from(d - b'0')))
    };
    let at = |i: usize, c: &[u8]| b.get(i).is_some_and(|x| c.contains(x));
    let (Some(y), Some(mo), Some(d), Some(h), Some(mi), Some(s)) = (
        digits(0, 4),
        digits(5, 2),
        digits(8, 2),
        digits(11, 2),
        digits(14, 2),
        digits(17, 2),
    ) else {
        return Err(format!("is not {form}"));
    };
    if !(at(4, b"-") && at(7, b"-") && at(10, b"Tt ") && at(13, b":") && at(16, b":")) {
        return Err(format!("is not {form}"));
    }
    let month_days = match mo {
        2 if y % 4 == 0 && (y % 100 != 0 || y % 400 == 0) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        1..=12 => 31,
        _ => return Err(format!("has month {mo}; it is 01-12")),
    };
    if !(1..=month_days).contains(&d) {
        return Err(format!("has day {d}; month {mo} of {y} has {month_days}"));
    }
    // 60: a leap second, read as the next second's start (RFC 3339 5.7).
    if h > 23 || mi > 59 || s > 60 {
        return Err(format!("has time {h:02}:{mi:02}:{s:02}, not a time of day"));
    }
    let mut i = 19;
    let mut ms = 0;
    if at(i, b".") {
        let start = i + 1;
        i = start;
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        if i == start {
            return Err(format!(
                "has a decimal point without digits; it is not {form}"
            ));
        }
        let frac = &text[start..i.min(start + 3)];
        ms = format!("{frac:0<3}").parse::<i64>().unwrap_or(0);
    }
    let offset_min = match b.get(i) {
        Some(b'Z' | b'z') if i + 1 == b.len() => 0,
        Some(sign @ (b'+' | b'-')) if i + 6 == b.len() && at(i + 3, b":") => {
            let (Some(oh), Some(om)) = (digits(i + 1, 2), digits(i + 4, 2)) else {
                return Err(format!(
                    "has an offset that is not +HH:MM; it is not {form}"
                ));
            };
            if oh > 23 || om > 59 {
                return Err(format!("has offset {oh:02}:{om:02}, beyond 23:59"));
            }
            let m = oh * 60 + om;
            if *sign == b'-' { -m } else { m }
        }
        _ => {
            return Err(format!(
                "does not end in Z or an offset +HH:MM; it is not {form}"
            ));
        }
    };
    let secs = days_from_civil(y, mo, d) * 86_400 + h * 3600 + mi * 60 + s - offset_min * 60;
    Ok(secs * 1000 + ms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_rfc_3339_utc() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56.
        assert_eq!(rfc3339(951_827_696), "2000-02-29T12:34:56Z");
        assert_eq!(rfc3339(1_700_000_000), "2023-11-14T22:13:20Z");
        assert_eq!(rfc3339(-1), "1969-12-31T23:59:59Z");
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2016, 1, 4), 16_804);
    }

    #[test]
    fn rfc_3339_times_read_back_to_the_millisecond() {
        for s in [0, 951_827_696, 1_700_000_000, -1, 4_102_444_799] {
            assert_eq!(parse_rfc3339_ms(&rfc3339(s)), Ok(s * 1000), "{s}");
        }
        let t = 1_700_000_000_000;
        assert_eq!(parse_rfc3339_ms("2023-11-14T22:13:20.5Z"), Ok(t + 500));
        assert_eq!(parse_rfc3339_ms("2023-11-14t22:13:20.123456z"), Ok(t + 123));
        assert_eq!(parse_rfc3339_ms("2023-11-14 23:13:20+01:00"), Ok(t));
        assert_eq!(parse_rfc3339_ms("2023-11-14T16:43:20-05:30"), Ok(t));
    }

    #[test]
    fn a_time_that_is_not_rfc_3339_is_refused_saying_why() {
        let why = |s: &str| parse_rfc3339_ms(s).expect_err(s);
        assert!(why("2023-11-14").contains("RFC 3339"));
        assert!(why("2023-11-14T22:13:20").contains("Z or an offset"));
        assert!(why("2023-02-29T00:00:00Z").contains("has 28"));
        assert!(why("2023-13-01T00:00:00Z").contains("month 13"));
        assert!(why("2023-11-14T24:00:00Z").contains("24:00:00"));
        assert!(why("2023-11-14T22:13:20.Z").contains("without digits"));
        assert!(why("2023-11-14T22:13:20+1:00").contains("RFC 3339"));
        assert!(why("yesterday").contains("RFC 3339"));
        assert!(why("２023-11-14T22:13:20Z").contains("RFC 3339"));
    }
}
