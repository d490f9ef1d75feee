//! What a frame looks at: the camera (VTK's terms) and the transfer function
//! (ParaView's colormap presets). Both are plain data, read from JSON files
//! by the CLI and the harness, and shared by the GL renderer and the CPU
//! reference. [`input`] loads a scene a front end names: the grid, and the
//! preset camera, transfer function and sample distance that fit it.

pub mod camera;
pub mod input;
pub mod presets;
pub mod transfer;

pub use camera::{Camera, CameraSpec};
pub use transfer::TransferFunction;
