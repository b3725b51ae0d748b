//! Comma-separated numeric flags (`--pose 4.5,4,0.7,0,0,0`), parsed and range-checked by clap so
//! that a bad value exits with status 2 and a message naming the flag.

/// One number within `lo..=hi`; `unit` follows the number in the message (" s", " m/s", "").
pub fn within(text: &str, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v}{unit} is not in {lo}..={hi}{unit}"))
    }
}

/// Comma-separated numbers, each within `lo..=hi`.
pub fn each_within(text: &str, lo: f64, hi: f64, unit: &str) -> Result<Vec<f64>, String> {
    text.split(',').map(|p| within(p, lo, hi, unit)).collect()
}

/// Parse exactly `N` comma-separated numbers.
pub fn numbers<const N: usize>(text: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated values, got {}",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (slot, part) in out.iter_mut().zip(&parts) {
        *slot = part
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("'{part}' is not a finite number"))?;
    }
    Ok(out)
}

/// Four values, each within `lo..=hi` (degrees); `what` names the joint in the message.
pub fn degrees_within(text: &str, lo: f64, hi: f64, what: &str) -> Result<[f64; 4], String> {
    let values = numbers::<4>(text)?;
    for (leg, v) in values.iter().enumerate() {
        if !(lo..=hi).contains(v) {
            return Err(format!(
                "{what} of leg {} is {v} deg, outside its limits {lo}..{hi} deg",
                leg + 1
            ));
        }
    }
    Ok(values)
}

/// A list of distinct leg numbers 1..=4.
pub fn legs(text: &str) -> Result<Vec<usize>, String> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim) {
        let leg: usize = part
            .parse()
            .map_err(|_| format!("'{part}' is not a leg number (1 to 4)"))?;
        if !(1..=4).contains(&leg) {
            return Err(format!("there is no leg {leg}: legs are numbered 1 to 4"));
        }
        if out.contains(&leg) {
            return Err(format!("leg {leg} is listed twice"));
        }
        out.push(leg);
    }
    out.sort_unstable();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_numbers_and_limits_are_checked() {
        assert_eq!(numbers::<3>("1, 2.5,-3").unwrap(), [1.0, 2.5, -3.0]);
        assert!(numbers::<3>("1,2").unwrap_err().contains("expected 3"));
        assert!(numbers::<2>("1,x").unwrap_err().contains("'x'"));
        assert!(numbers::<1>("inf").is_err());
        assert!(
            degrees_within("0,0,0,140", -135.0, 135.0, "hip")
                .unwrap_err()
                .contains("leg 4")
        );
        assert_eq!(legs("4,1").unwrap(), vec![1, 4]);
        assert!(legs("1,1").is_err());
        assert!(legs("5").is_err());
    }
}
