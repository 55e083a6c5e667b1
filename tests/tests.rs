//! Integration tests of the `vismatch` facade and binary: one test binary,
//! modules by subject (ripgrep's layout).

mod util;

mod auto_effects;
mod auto_scenes;
mod cli;
mod human;
mod operator;
mod pcond_cli;
