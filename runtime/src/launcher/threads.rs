//! What a role that does not exit is doing: its threads by name, scheduler state and the
//! kernel function they sleep in (`/proc/PID/task/*/{comm,stat,wchan}`), for the failure
//! message, so a hang names where it hangs.

use std::collections::BTreeMap;
use std::fs;

/// One thread's name, state letter and wait channel (`-` when it runs or is unknown).
fn thread_of(task: &std::path::Path) -> Option<(String, char, String)> {
    let comm = fs::read_to_string(task.join("comm")).ok()?;
    let stat = fs::read_to_string(task.join("stat")).ok()?;
    // `pid (comm) S …`: the state follows the last ')' (a name may hold one).
    let state = stat.rsplit_once(')')?.1.trim_start().chars().next()?;
    let wchan = fs::read_to_string(task.join("wchan")).unwrap_or_default();
    let wchan = match wchan.trim() {
        "" | "0" => "-".to_string(),
        w => w.to_string(),
    };
    Some((comm.trim().to_string(), state, wchan))
}

/// Whether `pid` is ending: its main thread has exited (a zombie) while the kernel ends the
/// rest of it (`/proc/PID/stat`'s state `Z`, or `X`).
pub fn exiting(pid: u32) -> bool {
    let path = std::path::PathBuf::from(format!("/proc/{pid}"));
    matches!(thread_of(&path), Some((_, 'Z' | 'X', _)))
}

/// `pid`'s threads, alike ones counted: e.g. `cpsloop-plant R -, rx-0 S futex_wait_queue,
/// net-1..4 ×4 S ep_poll` (empty when /proc has none of it).
pub fn describe(pid: u32) -> String {
    let Ok(tasks) = fs::read_dir(format!("/proc/{pid}/task")) else {
        return String::new();
    };
    let mut alike: BTreeMap<(String, char, String), usize> = BTreeMap::new();
    for task in tasks.flatten() {
        if let Some((comm, state, wchan)) = thread_of(&task.path()) {
            // Pool threads (`net-3`) count under their pool's name.
            let pool = match comm.rsplit_once('-') {
                Some((p, n)) if n.chars().all(|c| c.is_ascii_digit()) => format!("{p}-*"),
                _ => comm,
            };
            *alike.entry((pool, state, wchan)).or_default() += 1;
        }
    }
    alike
        .into_iter()
        .map(|((name, state, wchan), n)| match n {
            1 => format!("{name} {state} {wchan}"),
            n => format!("{name} ×{n} {state} {wchan}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_shows_its_own_thread() {
        std::thread::Builder::new()
            .name("probe-7".into())
            .spawn(|| std::thread::sleep(std::time::Duration::from_millis(300)))
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(50));
        let d = describe(std::process::id());
        assert!(d.contains("probe-* S"), "{d}");
        assert_eq!(describe(u32::MAX), "");
        assert!(!exiting(std::process::id()));
    }

    #[test]
    fn an_exited_child_not_yet_reaped_is_exiting() {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let until = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while !exiting(pid) && std::time::Instant::now() < until {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(exiting(pid), "a zombie reads as exiting");
        child.wait().unwrap();
        assert!(!exiting(pid), "a reaped process is gone");
    }
}
