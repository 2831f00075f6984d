//! `activeweave study FILE --out DIR`: runs a study into `DIR/study.sqlite` (resumable,
//! shardable) and, once every point is stored, writes the exports.

use super::output::{ensure_dir, outln};
use activeweave::check::short;
use activeweave::study::designs::draw_extremes;
use activeweave::study::export::export;
use activeweave::study::{
    run_study, RobotEvaluator, RunOptions, RunSummary, Shard, Store, StoreMeta, Study,
};
use std::path::{Path, PathBuf};

/// Arguments of `study`.
pub struct StudyArgs<'a> {
    pub file: &'a Path,
    pub out: &'a Path,
    pub resume: bool,
    pub shard: Shard,
    pub threads: Option<usize>,
    pub limit: Option<usize>,
}

/// The store of `shard` in `out`: `study.sqlite`, or `study-K-of-N.sqlite` for a slice.
pub fn store_path(out: &Path, shard: Shard) -> PathBuf {
    if shard.n == 1 {
        out.join("study.sqlite")
    } else {
        out.join(format!("study-{}-of-{}.sqlite", shard.k, shard.n))
    }
}

/// Writes and lists the exports of a complete store; with the study file, also the picture
/// of the Pareto front's extreme designs (`pareto_designs.png`).
pub fn export_store(store: &Store, out: &Path, study: Option<&Study>) -> anyhow::Result<()> {
    let meta = store.meta()?;
    let rows = store.rows()?;
    let mut exported = export(&rows, &meta.study_name, &meta.front, out)?;
    if let Some(front) = &exported.front {
        let path = out.join("pareto_designs.png");
        match study.map(|s| draw_extremes(s, front, &path)) {
            Some(Ok(())) => exported.files.push(path),
            Some(Err(e)) => outln!("the extreme designs were not drawn: {e}"),
            None => outln!(
                "the extreme designs are drawn from the study file: run `activeweave study FILE \
                 --out {} --resume` on the merged store to draw them",
                out.display()
            ),
        }
    }
    let names: Vec<String> = exported
        .files
        .iter()
        .map(|f| f.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned()))
        .collect();
    outln!("wrote {} in {}", names.join(", "), out.display());
    if let Some(f) = exported.front {
        outln!(
            "Pareto front ({} vs {}): {} of {} points, hypervolume {} against ({}, {})",
            f.objectives[1],
            f.objectives[0],
            f.points.len(),
            f.candidates,
            short(f.hypervolume),
            short(f.reference[0]),
            short(f.reference[1])
        );
    }
    Ok(())
}

fn print_summary(s: &RunSummary, form_findings: usize) {
    let overhead =
        if s.point_seconds > 0.0 { 100.0 * s.store_seconds / s.point_seconds } else { 0.0 };
    outln!(
        "computed {} points ({} failed) in {:.2} s; {} were stored before; {} of the shard's {} remain",
        s.computed,
        s.failed,
        s.seconds,
        s.already_stored,
        s.remaining,
        s.shard_points
    );
    outln!(
        "rest shapes form-found: {form_findings} (shared by points that differ only in load, gait \
         or equilibrium settings); store writes {:.1} ms = {:.2}% of the points' solve time",
        s.store_seconds * 1e3,
        overhead
    );
}

/// The `study` subcommand.
pub fn run(a: StudyArgs) -> anyhow::Result<()> {
    let study = Study::read(a.file)?;
    ensure_dir(a.out)?;
    let path = store_path(a.out, a.shard);
    let store =
        Store::create_or_resume(&path, &StoreMeta::of(&study, &a.shard.to_string()), a.resume)?;
    outln!("study \"{}\": {} points, store {}", study.name(), study.points.len(), path.display());
    let evaluator = RobotEvaluator::new(&study);
    let options = RunOptions { shard: a.shard, threads: a.threads, limit: a.limit, progress: true };
    let summary = run_study(&study.points, &evaluator, &store, &options)?;
    print_summary(&summary, evaluator.form_findings());
    for row in store.rows()? {
        if let (Err(e), true) = (&row.result, a.shard.contains(row.point.index)) {
            outln!("  point {} failed: {e}", row.point.index);
        }
    }
    if summary.remaining > 0 {
        outln!("{} points left: run again with --resume to continue", summary.remaining);
    } else if a.shard.n > 1 {
        outln!("shard {} complete: join the shards with `activeweave merge`", a.shard);
    } else {
        export_store(&store, a.out, Some(&study))?;
    }
    Ok(())
}
