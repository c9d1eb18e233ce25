//! Run outputs readable by other tools: TensorBoard event files and a PNG
//! learning curve, each written with no dependency.

pub mod learning_curve_png;
pub mod tensorboard;

pub use learning_curve_png::{write_band_plot, write_learning_curve, Band};
pub use tensorboard::EventWriter;
