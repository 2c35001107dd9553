//! The paper's four adaptation steps (§3.1–3.4) and the refined mode that goes beyond it.
