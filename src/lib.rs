//! vismatch facade
pub use vismatch_histogram as histogram;
pub use vismatch_io as io;
pub use vismatch_pipeline as pipeline;
pub use vismatch_tvi as tvi;
