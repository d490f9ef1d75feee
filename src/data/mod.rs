//! The paper's data files: which they are ([`registry`]), where they are
//! read from ([`lookup`]), how a missing one is downloaded into the user
//! cache (`download`, the cargo feature of that name; without it the cache
//! is only read) and how every one is checked before it is read
//! ([`verify`]). None is kept in the repository; the formats are read by
//! `grid::datasets`.

pub mod catalogue;
#[cfg(feature = "download")]
pub mod download;
pub mod lookup;
pub mod registry;
pub mod remote;
pub mod verify;

pub use lookup::{DataLookup, DataSource, DATA_DIR_ENV, DATA_URL_ENV};
pub use registry::DataFile;
pub use remote::Remote;
