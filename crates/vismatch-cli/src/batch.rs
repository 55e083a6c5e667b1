//! Many pictures in one command (`--out-dir`): a fixed number in flight, a progress bar, a
//! bad input costing one line; and sequences (`--sequence`), whose frames' adaptation follows
//! the eye's time course (docs/sequences.md).

use crate::args::{HiArgs, SequenceOptions};
use crate::sequence::{self, AdaptationFile};
use crate::{check_output_dir, ensure_dir, read_input, render, Failure, Frame};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Instant;
use vismatch_pipeline::temporal::{Adapter, FovealLevels};
use vismatch_pipeline::{measure_levels, Adaptation, Compat};

/// One input and its files.
struct Item {
    input: PathBuf,
    output: PathBuf,
    json: Option<PathBuf>,
}

impl Item {
    fn frame(&self) -> Frame<'_> {
        Frame {
            input: &self.input,
            output: Some(&self.output),
            json: self.json.as_deref(),
            map: None,
        }
    }

    /// True when every output exists and is at least as new as the input.
    fn up_to_date(&self) -> bool {
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        let Some(input) = modified(&self.input) else { return false };
        std::iter::once(&self.output)
            .chain(self.json.as_ref())
            .all(|p| modified(p).is_some_and(|t| t >= input))
    }
}

/// What happened to one input.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Written,
    Skipped,
    Failed(u8),
}

/// The shared state of a run: its progress bar, what each input came to, the stop flag.
struct Progress {
    bar: ProgressBar,
    outcomes: Mutex<Vec<Option<Outcome>>>,
    stop: AtomicBool,
    fail_fast: bool,
}

impl Progress {
    fn record(&self, i: usize, result: Result<Outcome, Failure>) {
        let outcome = match result {
            Ok(o) => o,
            Err(f) => {
                // One line a bad input, above the bar.
                self.bar.suspend(|| eprintln!("vismatch: error: {}", f.message()));
                if self.fail_fast {
                    self.stop.store(true, Ordering::SeqCst);
                }
                Outcome::Failed(f.code())
            }
        };
        if let Ok(mut o) = self.outcomes.lock() {
            o[i] = Some(outcome);
        }
        self.bar.inc(1);
    }
}

/// Runs `work(i)` for `0..n` on `jobs` threads, in order of `i` as each thread frees up: at
/// most `jobs` pictures in memory at once. (Plain threads rather than rayon's pool, whose
/// work stealing would start another picture inside a waiting one; each picture's own stages
/// use the pool.) Every index is handed out exactly once, also after a stop, so a sequence's
/// frames can wait for their turn.
fn for_each_bounded(n: usize, jobs: usize, work: impl Fn(usize) + Sync) {
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.min(n).max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                work(i);
            });
        }
    });
}

/// The paper mode's adaptation through a sequence, one frame after another: frame `i` takes
/// its turn when frame `i − 1` has taken its own (or has failed before measuring).
struct Chain {
    state: Mutex<(usize, Adapter)>,
    turn: Condvar,
}

impl Chain {
    /// Waits for frame `i`'s turn, runs `f` on the adapter, and passes the turn on.
    fn take_turn<T>(&self, i: usize, f: impl FnOnce(&mut Adapter) -> T) -> T {
        let mut g = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        while g.0 != i {
            g = self.turn.wait(g).unwrap_or_else(std::sync::PoisonError::into_inner);
        }
        let out = f(&mut g.1);
        g.0 += 1;
        self.turn.notify_all();
        out
    }
}

/// `vismatch IN... --out-dir DIR`: each input to DIR/<stem>.<ext>.
pub(crate) fn run(hi: &HiArgs, dir: &Path, command_line: &str) -> Result<(), Failure> {
    let ext = hi.format_ext();
    let mut stems = std::collections::HashMap::new();
    let mut items = Vec::new();
    for input in &hi.inputs {
        let stem = sequence::stem_of(input);
        if let Some(other) = stems.insert(stem.clone(), input) {
            return Err(Failure::Usage(format!(
                "{} and {} would both be written to {}",
                other.display(),
                input.display(),
                dir.join(format!("{stem}.{ext}")).display()
            )));
        }
        let json = hi.batch.reports.then(|| dir.join(format!("{stem}.json")));
        items.push(Item { input: input.clone(), output: dir.join(format!("{stem}.{ext}")), json });
    }
    ensure_dir(dir)?;
    check_output_dir(&items[0].output)?;
    let start = Instant::now();
    let target =
        if hi.batch.quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() };
    let bar = ProgressBar::with_draw_target(Some(items.len() as u64), target);
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} pictures, {elapsed} (eta {eta})")
    {
        bar.set_style(style);
    }
    let progress = Progress {
        bar,
        outcomes: Mutex::new(vec![None; items.len()]),
        stop: AtomicBool::new(false),
        fail_fast: hi.batch.fail_fast,
    };
    match (hi.sequence, hi.config.compat) {
        (None, _) => independent(hi, &items, &progress, command_line),
        (Some(seq), Compat::Paper) => paper_sequence(hi, &items, &progress, &seq, command_line),
        (Some(seq), Compat::Pcond) => pcond_sequence(hi, &items, &progress, &seq, command_line),
    }
    progress.bar.finish_and_clear();
    let outcomes = progress.outcomes.into_inner().unwrap_or_default();
    summarise(&outcomes, start, hi.batch.quiet)
}

/// The summary line, and the run's exit: 2 if any input failed (3 if only outputs did).
fn summarise(outcomes: &[Option<Outcome>], start: Instant, quiet: bool) -> Result<(), Failure> {
    let count = |f: &dyn Fn(Outcome) -> bool| outcomes.iter().flatten().filter(|o| f(**o)).count();
    let written = count(&|o| o == Outcome::Written);
    let skipped = count(&|o| o == Outcome::Skipped);
    let failed = count(&|o| matches!(o, Outcome::Failed(_)));
    let not_run = outcomes.iter().filter(|o| o.is_none()).count();
    if !quiet {
        let secs = start.elapsed().as_secs_f64();
        let mut line = format!("vismatch: {written} written");
        if skipped > 0 {
            line += &format!(", {skipped} skipped (newer than their input; --force writes them)");
        }
        if failed > 0 {
            line += &format!(", {failed} failed");
        }
        if not_run > 0 {
            line += &format!(", {not_run} not run (--fail-fast)");
        }
        line += &format!(" in {secs:.1} s");
        if written > 0 && secs > 0.0 {
            line += &format!(" ({:.2} pictures/s)", written as f64 / secs);
        }
        eprintln!("{line}");
    }
    let worst = outcomes
        .iter()
        .flatten()
        .filter_map(|o| match o {
            Outcome::Failed(c) => Some(*c),
            _ => None,
        })
        // Input failures (2) first, then outputs (3), then arguments (1).
        .max_by_key(|c| match c {
            2 => 3,
            3 => 2,
            _ => 1,
        });
    match worst {
        Some(code) => Err(Failure::Reported(code)),
        None => Ok(()),
    }
}

/// `item` mapped with `config` (its own adaptation), or skipped when it is up to date and the
/// run is not forced.
fn written_unless_up_to_date(
    hi: &HiArgs,
    item: &Item,
    config: &vismatch_pipeline::Config,
    command_line: &str,
) -> Result<Outcome, Failure> {
    if !hi.batch.force && item.up_to_date() {
        return Ok(Outcome::Skipped);
    }
    render(hi, &item.frame(), config, Adaptation::Own, command_line).map(|()| Outcome::Written)
}

/// Each input on its own.
fn independent(hi: &HiArgs, items: &[Item], progress: &Progress, command_line: &str) {
    for_each_bounded(items.len(), hi.batch.jobs, |i| {
        if progress.stop.load(Ordering::SeqCst) {
            return;
        }
        progress.record(i, written_unless_up_to_date(hi, &items[i], &hi.config, command_line));
    });
}

/// The paper mode's sequence: every frame measured (also one that is up to date, whose state
/// the next frames need), its state followed from the last in frame order, then mapped.
fn paper_sequence(
    hi: &HiArgs,
    items: &[Item],
    progress: &Progress,
    seq: &SequenceOptions,
    command_line: &str,
) {
    let adapter = match Adapter::for_config(seq.model, &hi.config) {
        Ok(a) => a,
        Err(e) => {
            progress.record(0, Err(Failure::Usage(crate::chain(&e))));
            return;
        }
    };
    let chain = Chain { state: Mutex::new((0, adapter)), turn: Condvar::new() };
    let model = seq.model;
    for_each_bounded(items.len(), hi.batch.jobs, |i| {
        let item = &items[i];
        if progress.stop.load(Ordering::SeqCst) {
            // Pass the turn on: a later frame already in flight waits for it.
            chain.take_turn(i, |_| ());
            return;
        }
        let mut took_turn = false;
        let mut follow = |own: &FovealLevels| {
            took_turn = true;
            let (levels, start) = chain.take_turn(i, |a| a.next(own));
            Ok((levels, sequence::paper_note(start, &model)))
        };
        let result = if !hi.batch.force && item.up_to_date() {
            read_input(&item.input, &hi.read)
                .and_then(|pic| {
                    measure_levels(pic, &hi.config).map_err(|e| {
                        Failure::Input(format!("{}: {}", item.input.display(), crate::chain(&e)))
                    })
                })
                .map(|levels| {
                    let _ = follow(&levels);
                    Outcome::Skipped
                })
        } else {
            render(hi, &item.frame(), &hi.config, Adaptation::Follow(&mut follow), command_line)
                .map(|()| Outcome::Written)
        };
        if !took_turn {
            // Failed before its measurement: the frame is left out of the sequence.
            chain.take_turn(i, |_| ());
        }
        progress.record(i, result);
    });
}

/// The pcond mode's sequence (ran2tiff): every frame measured first, as the moving histogram
/// spans the whole sequence's range; then each mapped with its histogram (pcond `-I`).
fn pcond_sequence(
    hi: &HiArgs,
    items: &[Item],
    progress: &Progress,
    seq: &SequenceOptions,
    command_line: &str,
) {
    let measured: Vec<Mutex<Option<Result<AdaptationFile, Failure>>>> =
        items.iter().map(|_| Mutex::new(None)).collect();
    for_each_bounded(items.len(), hi.batch.jobs, |i| {
        if progress.stop.load(Ordering::SeqCst) {
            return;
        }
        let m = sequence::measure(&items[i].input, &hi.read, &hi.config);
        if m.is_err() && hi.batch.fail_fast {
            progress.stop.store(true, Ordering::SeqCst);
        }
        if let Ok(mut slot) = measured[i].lock() {
            *slot = Some(m);
        }
    });
    let mut good = Vec::new();
    for (i, slot) in measured.into_iter().enumerate() {
        match slot.into_inner().ok().flatten() {
            Some(Ok(f)) => good.push((i, f)),
            Some(Err(e)) => progress.record(i, Err(e)),
            None => {}
        }
    }
    if progress.stop.load(Ordering::SeqCst) || good.is_empty() {
        return;
    }
    let refs: Vec<&AdaptationFile> = good.iter().map(|(_, f)| f).collect();
    let states = match sequence::pcond_states(&refs, seq.history_weight) {
        Ok(s) => s,
        Err(e) => {
            for (i, _) in &good {
                progress.record(
                    *i,
                    Err(Failure::Input(format!("{}: {}", items[*i].input.display(), e.message()))),
                );
            }
            return;
        }
    };
    for_each_bounded(good.len(), hi.batch.jobs, |k| {
        let i = good[k].0;
        if progress.stop.load(Ordering::SeqCst) {
            return;
        }
        let mut config = hi.config.clone();
        config.precomputed_histogram = sequence::histogram_rows(&states[k]);
        progress.record(i, written_unless_up_to_date(hi, &items[i], &config, command_line));
    });
}
