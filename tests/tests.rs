//! Integration tests of the `vismatch` facade and binary: one test binary,
//! modules by subject (ripgrep's layout).

mod util;

mod accuracy;
mod auto_effects;
mod auto_scenes;
mod bad_files;
mod cli;
mod corpus;
mod docs_paths;
mod fixations;
mod hard_cases;
mod hdr;
mod human;
mod layers;
mod module_graph;
mod operator;
mod pcond_cli;
mod properties;
mod report;
mod sequence_scenes;
mod sequences;
mod visibility;
