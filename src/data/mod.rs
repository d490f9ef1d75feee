//! The paper's data files: which they are ([`registry`]), where they are
//! read from ([`lookup`]), how a missing one is downloaded into the user
//! cache ([`download`]) and how every one is checked before it is read
//! ([`verify`]). None is kept in the repository; the formats are read by
//! `grid::datasets`.

pub mod catalogue;
pub mod download;
pub mod lookup;
pub mod registry;
pub mod verify;

pub use download::Remote;
pub use lookup::{DataLookup, DataSource, DATA_DIR_ENV, DATA_URL_ENV};
pub use registry::DataFile;
