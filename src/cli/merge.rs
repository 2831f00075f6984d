//! `activeweave merge STORES... -o OUT`: joins the shard stores of one study into
//! `OUT/study.sqlite` and, when every point is there, writes the exports into OUT.

use super::output::{ensure_dir, outln};
use super::study::export_store;
use activeweave::study::Store;
use std::path::{Path, PathBuf};

/// The `merge` subcommand.
pub fn run(stores: &[PathBuf], out: &Path) -> anyhow::Result<()> {
    ensure_dir(out)?;
    let path = out.join("study.sqlite");
    let merged = Store::merge(stores, &path)?;
    let meta = merged.meta()?;
    let stored = merged.finished()?.len();
    outln!(
        "merged {} stores into {}: {stored} of {} points",
        stores.len(),
        path.display(),
        meta.point_count
    );
    if stored == meta.point_count {
        export_store(&merged, out, None)?;
    } else {
        outln!(
            "{} points missing: run `activeweave study FILE --out {} --resume` to compute them",
            meta.point_count - stored,
            out.display()
        );
    }
    Ok(())
}
