//! What a job gives back besides its result folder.

/// What a job that fits, checks or studies gives back: the text the command prints
/// and the figures of the main JSON file it wrote (`result.json`, `validation.json`,
/// `cushion.json`, a study's `summary.json`), for callers that go on with them.
#[derive(Debug, Clone)]
pub struct Findings {
    pub text: String,
    pub figures: serde_json::Value,
    /// The plots of its report (SVG), for a study's page to show the key ones.
    pub plots: Vec<String>,
}
