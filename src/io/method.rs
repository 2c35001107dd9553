//! The adaptation method, one type for every place that names it: the fit (`adapt`), the project file
//! (DESIGN §4), `report.json`, the CLI's `--method` and the editor's Pipeline panel.

use serde::{Deserialize, Serialize};

/// Which local fit to run.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's cylindrical projection (§3.3).
    #[default]
    Paper,
    /// The paper's result refined by regularised closest-point iterations (`adapt::refine`).
    Refined,
}

impl Method {
    /// `paper` or `refined`, as in the CLI, the project file and `report.json`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Refined => "refined",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Method;

    #[test]
    fn files_and_the_cli_spell_the_method_the_same() {
        for m in [Method::Paper, Method::Refined] {
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{}\"", m.name()));
            let parsed = <Method as clap::ValueEnum>::from_str(m.name(), false).unwrap();
            assert_eq!(parsed, m);
        }
    }
}
