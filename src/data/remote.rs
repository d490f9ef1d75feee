//! Where the user cache's missing files come from (`lookup`; fetched by
//! `download`, a cargo feature of its own).

use std::time::Duration;

/// Where files come from and how long to wait for them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Remote {
    /// Files are fetched as `BASE/<file name>`.
    pub base_url: String,
    /// The longest wait to connect, and for each read of the body.
    pub timeout: Duration,
}

/// The default wait: long enough for a slow link, short enough that a dead
/// one is reported within a minute.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(30);
