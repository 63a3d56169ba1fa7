//! An output that could not be written (a full disk) makes the run incomplete: the summary
//! says so, naming the file, whenever summary.json itself can still be written.

use std::path::Path;

use anyhow::Result;

use super::Summary;

impl Summary {
    /// Writing `file` failed with `e`: the run is incomplete, and its failure names the file
    /// (after the failure the run already had, if any).
    pub fn output_failed(&mut self, file: &Path, e: &anyhow::Error) {
        let why = format!("writing {} failed: {e:#}", file.display());
        tracing::error!("{why}");
        self.complete = false;
        self.failure = Some(match self.failure.take() {
            Some(earlier) => format!("{earlier}; {why}"),
            None => why,
        });
    }

    /// Writes DIR/summary.json again (after [`Summary::output_failed`]).
    pub fn rewrite(&self, dir: &Path) -> Result<()> {
        self.write(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_failure_makes_the_run_incomplete_and_names_the_file() {
        let mut s = Summary {
            complete: true,
            ..Summary::default()
        };
        let e = anyhow::anyhow!("No space left on device (os error 28)");
        s.output_failed(Path::new("out/run/trajectory.csv"), &e);
        assert!(!s.complete);
        assert_eq!(
            s.failure.as_deref(),
            Some("writing out/run/trajectory.csv failed: No space left on device (os error 28)")
        );
        s.output_failed(Path::new("r.mcap"), &e);
        assert!(s
            .failure
            .as_deref()
            .is_some_and(|f| f.contains("; writing r.mcap failed")));
    }
}
