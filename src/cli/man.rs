//! `shovel man DIR`: the man pages, one per command — `shovel.1`, `shovel-check.1`, …,
//! `shovel-sweep-merge.1` — rendered from the clap definition with `clap_mangen`. The copies in
//! `docs/man/` are these pages; a test regenerates them and fails when they differ, so a flag
//! changed without regenerating the pages fails CI. The pages name the package version, not the
//! commit (`--version` does), so they change only when the interface does.

use super::args::{Cli, ManArgs};
use super::failure::{Failure, Outcome};
use super::stdio;
use clap::{Command, CommandFactory};

/// Every page, as (file name, roff text): the top-level command's first, then each subcommand
/// depth-first in declaration order. Hidden commands and clap's `help` get none.
pub fn pages() -> std::io::Result<Vec<(String, Vec<u8>)>> {
    let mut cmd = without_help_subcommands(Cli::command().version(env!("CARGO_PKG_VERSION")));
    // Built once here so that every subcommand knows its full name (`shovel-sweep-merge`).
    cmd.build();
    let mut pages = Vec::new();
    render(&cmd, &mut pages)?;
    Ok(pages)
}

fn render(cmd: &Command, pages: &mut Vec<(String, Vec<u8>)>) -> std::io::Result<()> {
    let man = clap_mangen::Man::new(cmd.clone())
        .source(format!("shovel {}", env!("CARGO_PKG_VERSION")))
        .manual("shovel manual");
    let mut text = Vec::new();
    man.render(&mut text)?;
    pages.push((man.get_filename(), text));
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        render(sub, pages)?;
    }
    Ok(())
}

/// `shovel help` and `shovel sweep help` are clap's own; a page each would only repeat the
/// parent's.
fn without_help_subcommands(cmd: Command) -> Command {
    let names: Vec<String> = cmd.get_subcommands().map(|s| s.get_name().to_owned()).collect();
    names
        .into_iter()
        .fold(cmd.disable_help_subcommand(true), |cmd, name| {
            cmd.mut_subcommand(name, without_help_subcommands)
        })
}

pub(super) fn run(args: &ManArgs) -> Outcome {
    let cannot = |err: std::io::Error| Failure::user(format!("cannot write the man pages: {err}"));
    let pages = pages().map_err(cannot)?;
    std::fs::create_dir_all(&args.dir)
        .map_err(|err| Failure::user(format!("cannot create `{}`: {err}", args.dir.display())))?;
    for (name, text) in &pages {
        let path = args.dir.join(name);
        crate::output::replace(&path, text)
            .map_err(|err| Failure::user(format!("cannot write `{}`: {err}", path.display())))?;
    }
    stdio::eprintln(format!(
        "wrote {} man pages to `{}`",
        pages.len(),
        args.dir.display()
    ));
    Ok(())
}
