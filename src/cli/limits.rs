//! Resource limits of the commands that load a user's scan: the largest scan accepted, from a flag,
//! the `FACEFIT_MAX_TRIANGLES` environment variable or `io::DEFAULT_MAX_TRIANGLES`, so a file far
//! beyond what the pipeline is sized for is refused with a message before it exhausts memory.

use anyhow::Context as _;

use crate::io::DEFAULT_MAX_TRIANGLES;

/// The environment variable that sets the scan triangle limit when no flag does.
pub const MAX_TRIANGLES_ENV: &str = "FACEFIT_MAX_TRIANGLES";

/// The triangle limit for a scan: `flag` when given, else `FACEFIT_MAX_TRIANGLES` when set, else
/// `DEFAULT_MAX_TRIANGLES`. A value that is not a positive integer is an error naming where it came from.
pub fn scan_triangle_limit(flag: Option<usize>) -> anyhow::Result<usize> {
    let limit = match (flag, std::env::var(MAX_TRIANGLES_ENV)) {
        (Some(n), _) => n,
        (None, Ok(text)) => parse_limit(&text).with_context(|| {
            format!("{MAX_TRIANGLES_ENV}={text:?} is not a positive number of triangles")
        })?,
        (None, Err(std::env::VarError::NotPresent)) => DEFAULT_MAX_TRIANGLES,
        (None, Err(e)) => anyhow::bail!("{MAX_TRIANGLES_ENV}: {e}"),
    };
    anyhow::ensure!(limit > 0, "the triangle limit must be at least 1");
    Ok(limit)
}

/// A positive integer, with `_` allowed as a digit separator (`20_000_000`).
fn parse_limit(text: &str) -> anyhow::Result<usize> {
    let n: usize = text.trim().replace('_', "").parse()?;
    anyhow::ensure!(n > 0, "zero");
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_parse_with_separators_and_refuse_zero_and_words() {
        assert_eq!(parse_limit("20_000_000").unwrap(), 20_000_000);
        assert_eq!(parse_limit(" 5000 ").unwrap(), 5000);
        assert!(parse_limit("0").is_err());
        assert!(parse_limit("lots").is_err());
        assert!(parse_limit("-3").is_err());
        assert_eq!(scan_triangle_limit(Some(7)).unwrap(), 7);
        assert!(scan_triangle_limit(Some(0)).is_err());
    }
}
