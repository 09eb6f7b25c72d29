//! What a job gives back besides its result folder.

/// What a job that fits, checks or studies gives back: the text the command prints
/// and the figures of the main JSON file it wrote (`result.json`, `validation.json`,
/// `cushion.json`, a study's `summary.json`), for callers that go on with them: `T`
/// is the job's result struct, the JSON file written from it.
#[derive(Debug, Clone)]
pub struct Findings<T> {
    pub text: String,
    pub figures: T,
    /// The plots of its report (SVG), for a study's page to show the key ones.
    pub plots: Vec<String>,
}
