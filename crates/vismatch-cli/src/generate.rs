//! `vismatch completions SHELL` and `vismatch man`: shell completions and the man page,
//! generated from the very clap definitions the arguments are parsed with (clap_complete,
//! clap_mangen), so neither can fall behind the options.
//!
//! The front end dispatches `pcond`, `histogram` and `smooth` by name before clap sees the
//! arguments (pcond's syntax is not clap's), so the tree of commands is put together here,
//! for generation only.

use crate::args::LowArgs;
use crate::sequence::{HistogramArgs, SmoothArgs};
use crate::Failure;
use clap::{Arg, CommandFactory};
use clap_complete::Shell;
use std::ffi::OsString;
use std::io::Write;

/// `vismatch completions SHELL`.
fn completions_command() -> clap::Command {
    clap::Command::new("completions")
        .about("Print the shell completion script for SHELL on standard output")
        .arg(
            Arg::new("shell")
                .value_name("SHELL")
                .required(true)
                .value_parser(clap::value_parser!(Shell))
                .help("bash, zsh, fish, powershell or elvish"),
        )
}

/// `vismatch man`.
fn man_command() -> clap::Command {
    clap::Command::new("man").about("Print the man page (roff) on standard output")
}

/// Every command line of `vismatch`: the main command, with each name-dispatched subcommand
/// under it.
pub(crate) fn command() -> clap::Command {
    LowArgs::command()
        .subcommand(crate::pcond::command())
        .subcommand(HistogramArgs::command().name("histogram").about(
            "Measure one frame of a sequence, for `vismatch smooth` (a render farm's first step)",
        ))
        .subcommand(SmoothArgs::command().name("smooth").about(
            "Each frame's adaptation state from the measurements of a sequence, in frame order",
        ))
        .subcommand(completions_command())
        .subcommand(man_command())
        // The inputs are required only when no subcommand is named.
        .subcommand_negates_reqs(true)
        .args_conflicts_with_subcommands(true)
}

/// Writes to standard output, a closed pipe (`vismatch man | head`) ending quietly.
fn print(bytes: &[u8]) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Failure::Output(format!("<stdout>: {e}"))),
    }
}

/// `argv[2..]` parsed by `cmd`: `None` when they asked for help (printed), or the one-line
/// usage error.
fn parse_sub(cmd: clap::Command, argv: &[OsString]) -> Result<Option<clap::ArgMatches>, Failure> {
    let name = cmd.get_name().to_string();
    match cmd.no_binary_name(true).try_get_matches_from(&argv[2..]) {
        Ok(m) => Ok(Some(m)),
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {
            let _ = e.print();
            Ok(None)
        }
        Err(e) => {
            let first = crate::one_line(&e.to_string());
            Err(Failure::Usage(format!("{first} (see vismatch {name} --help)")))
        }
    }
}

/// `vismatch completions SHELL` (`argv[1]` is `completions`).
pub(crate) fn completions(argv: &[OsString]) -> Result<(), Failure> {
    let Some(matches) = parse_sub(completions_command(), argv)? else { return Ok(()) };
    let shell = *matches.get_one::<Shell>("shell").expect("required");
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut command(), "vismatch", &mut script);
    print(&script)
}

/// `vismatch man` (`argv[1]` is `man`): vismatch(1), with a section for each subcommand
/// (its synopsis, description and options) after the main command's.
pub(crate) fn man(argv: &[OsString]) -> Result<(), Failure> {
    if parse_sub(man_command(), argv)?.is_none() {
        return Ok(());
    }
    let root = command();
    let mut page = Vec::new();
    let fail = |e: std::io::Error| Failure::Output(format!("<stdout>: {e}"));
    clap_mangen::Man::new(root.clone()).render(&mut page).map_err(fail)?;
    for sub in root.get_subcommands() {
        let name = format!("vismatch {}", sub.get_name());
        let sub = sub.clone().name(name.clone()).bin_name(name.clone());
        let man = clap_mangen::Man::new(sub);
        let mut part = Vec::new();
        man.render_synopsis_section(&mut part).map_err(fail)?;
        man.render_description_section(&mut part).map_err(fail)?;
        man.render_options_section(&mut part).map_err(fail)?;
        // The subcommand's own sections become subsections of one section named after it.
        let text = String::from_utf8_lossy(&part).replace(".SH ", ".SS ");
        page.extend_from_slice(format!(".SH \"{}\"\n", name.to_uppercase()).as_bytes());
        page.extend_from_slice(text.as_bytes());
    }
    print(&page)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tree_of_commands_is_well_formed() {
        // clap's own consistency checks (duplicate names, bad requirements) run on build.
        let cmd = command();
        cmd.clone().debug_assert();
        let names: Vec<&str> = cmd.get_subcommands().map(|s| s.get_name()).collect();
        assert_eq!(names, ["pcond", "histogram", "smooth", "completions", "man"], "every one");
    }
}
