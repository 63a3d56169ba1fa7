//! A role whose launcher died: once its runner has told the peers what they are owed (the
//! plant's stop frame), it exits at once, without tearing down its iceoryx2 node and ports.
//! That teardown removes files under the iceoryx2 folder and cleans the dead launcher's node
//! too: file system work that, on a busy or discarding disk, kept a role alive for seconds
//! after its launcher. Nobody waits for the role any more; what it leaves is a dead node's
//! files, which the next launcher of the loop id or `cpsloop clean` removes.

use std::io::Write;

use anyhow::Result;

/// Exits the process at once if the launcher that started this role is gone (a role
/// started by hand never is); otherwise returns. `done` is how the role's runner ended.
pub(super) fn exit_if_orphaned(done: &Result<()>) {
    let Ok(Some(launcher)) = super::launcher_pid() else {
        return;
    };
    if rustix::process::getppid() == Some(launcher) {
        return;
    }
    let code = match done {
        Ok(()) => 0,
        Err(e) => {
            // Errors ignored: the launcher that read the pipe is gone.
            let _ = writeln!(std::io::stderr(), "error: {e:#} (its launcher is gone)");
            crate::runner::Stalled::find(e).map_or(1, |s| i32::from(s.exit_code()))
        }
    };
    std::process::exit(code)
}
