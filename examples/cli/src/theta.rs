// SPDX-License-Identifier: MIT OR Apache-2.0
//! Lists of critical angles on the command line.
//!
//! A list is comma-separated items, each either one angle (`30`) or a range `start:stop:step`
//! (`0:90:5`), all in degrees. A range yields `start + i step` for i = 0, 1, ... while the value
//! does not pass `stop` (up to a relative 1e-9 of a step, so `0:90:5` includes 90 and
//! `0:1:0.1` includes 1); `stop` itself is included only when it lands on the grid
//! (`0:90:7` ends at 84). Generated values are rounded to 1e-9 degree so that `0:1:0.1` gives
//! 0.3 rather than 0.30000000000000004. The result is sorted ascending; every angle must be in
//! [0, 90] and appear once.

/// Most angles one list may hold (guards against `0:90:1e-9`).
pub const MAX_THETAS: usize = 10_000;

/// The default list of the sweep: the paper's Fig. 2, 0 to 90 degrees in 5 degree steps.
pub const DEFAULT_THETAS: &str = "0:90:5";

/// A parsed, sorted list of critical angles in degrees (what `--theta` holds).
#[derive(Clone, Debug, PartialEq)]
pub struct ThetaList(pub Vec<f64>);

fn number(s: &str, what: &str) -> Result<f64, String> {
    let t = s.trim();
    let v: f64 = t
        .parse()
        .map_err(|_| format!("{what} '{t}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{what} '{t}' is not finite"));
    }
    Ok(v)
}

fn in_range(v: f64) -> Result<f64, String> {
    if (0.0..=90.0).contains(&v) {
        Ok(v + 0.0) // -0 becomes +0
    } else {
        Err(format!("angle {v} is outside [0, 90] degrees"))
    }
}

/// Parses one critical angle in degrees (finite, in [0, 90]).
pub fn parse_theta(s: &str) -> Result<f64, String> {
    in_range(number(s, "angle")?)
}

/// Parses a list of critical angles (see the module doc for the syntax).
pub fn parse_theta_list(s: &str) -> Result<ThetaList, String> {
    if s.trim().is_empty() {
        return Err("empty list of angles".into());
    }
    let mut out: Vec<f64> = Vec::new();
    for item in s.split(',') {
        let item = item.trim();
        if item.is_empty() {
            return Err(format!("empty item in angle list '{s}'"));
        }
        let parts: Vec<&str> = item.split(':').collect();
        match parts.as_slice() {
            [one] => out.push(parse_theta(one)?),
            [a, b, c] => {
                let start = in_range(number(a, "range start")?)?;
                let stop = in_range(number(b, "range stop")?)?;
                let step = number(c, "range step")?;
                if step <= 0.0 {
                    return Err(format!("range step must be positive in '{item}'"));
                }
                if stop < start {
                    return Err(format!("range stop is below its start in '{item}'"));
                }
                let n = ((stop - start) / step + 1e-9).floor();
                if n + 1.0 + out.len() as f64 > MAX_THETAS as f64 {
                    return Err(format!("more than {MAX_THETAS} angles in '{item}'"));
                }
                for i in 0..=(n as usize) {
                    let v = if i == 0 {
                        start
                    } else {
                        ((start + i as f64 * step) * 1e9).round() / 1e9
                    };
                    out.push(v.min(stop));
                }
            }
            _ => {
                return Err(format!("'{item}' is neither an angle nor start:stop:step"));
            }
        }
        if out.len() > MAX_THETAS {
            return Err(format!("more than {MAX_THETAS} angles"));
        }
    }
    out.sort_by(f64::total_cmp);
    if let Some(w) = out.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("angle {} appears twice", w[0]));
    }
    Ok(ThetaList(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_ranges() {
        assert_eq!(
            parse_theta_list("0,30,90").unwrap().0,
            vec![0.0, 30.0, 90.0]
        );
        let d = parse_theta_list(DEFAULT_THETAS).unwrap().0;
        assert_eq!(d.len(), 19);
        assert!(d.iter().enumerate().all(|(i, &t)| t == 5.0 * i as f64));
        assert_eq!(parse_theta_list("0:90:7").unwrap().0.last(), Some(&84.0));
        assert_eq!(
            parse_theta_list("0:1:0.1").unwrap().0,
            vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
        );
        assert_eq!(
            parse_theta_list(" 60 , 10:30:10 ").unwrap().0,
            vec![10.0, 20.0, 30.0, 60.0]
        );
        assert_eq!(parse_theta_list("45:45:1").unwrap().0, vec![45.0]);
    }

    #[test]
    fn bad_lists_are_refused() {
        for bad in [
            "",
            " ",
            "0,,30",
            "abc",
            "-5",
            "91",
            "90.0001",
            "nan",
            "inf",
            "0:90",
            "0:90:0",
            "0:90:-5",
            "50:10:5",
            "0:100:10",
            "0:90:5:1",
            "30,30",
            "0:10:5,10",
            "0:90:1e-6",
        ] {
            assert!(parse_theta_list(bad).is_err(), "accepted '{bad}'");
        }
        assert!(parse_theta("90").is_ok() && parse_theta("0").is_ok());
        assert!(parse_theta("-0.1").is_err() && parse_theta("x").is_err());
    }
}
