//! vismatch facade
pub use vismatch_acuity as acuity;
pub use vismatch_color as color;
pub use vismatch_glare as glare;
pub use vismatch_histogram as histogram;
pub use vismatch_io as io;
pub use vismatch_pipeline as pipeline;
pub use vismatch_tvi as tvi;
