//! Run outputs readable by other tools: TensorBoard event files and a PNG
//! learning curve, each written with no dependency, and MCAP recordings of
//! envs for Foxglove.

pub mod learning_curve_png;
pub mod mcap_recording;
pub mod tensorboard;

pub use learning_curve_png::{write_band_plot, write_learning_curve, Band};
pub use mcap_recording::{Recording, TOPICS};
pub use tensorboard::EventWriter;
