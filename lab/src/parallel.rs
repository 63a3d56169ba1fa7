//! A small work pool: maps items on up to `jobs` std threads, results in item order.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, Result};

/// Applies `f` to every item on up to `jobs` threads and returns the results in the order of
/// `items`. `done(i, &result)` is called from the worker as each finishes. The first error
/// stops the remaining work and is returned.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: &(dyn Fn(&T) -> Result<R> + Sync),
    done: &(dyn Fn(usize, &R) + Sync),
) -> Result<Vec<R>> {
    let next = AtomicUsize::new(0);
    let abort = AtomicBool::new(false);
    let slots: Mutex<Vec<Option<Result<R>>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    let workers = jobs.clamp(1, items.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                if abort.load(Ordering::Relaxed) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(i) else { break };
                let r = f(item);
                match &r {
                    Ok(v) => done(i, v),
                    Err(_) => abort.store(true, Ordering::Relaxed),
                }
                if let Ok(mut s) = slots.lock() {
                    s[i] = Some(r);
                }
            });
        }
    });
    let slots = slots
        .into_inner()
        .map_err(|_| anyhow!("a worker thread panicked"))?;
    let mut out = Vec::with_capacity(items.len());
    for (i, slot) in slots.into_iter().enumerate() {
        match slot {
            Some(r) => out.push(r?),
            None => return Err(anyhow!("item {i} did not run (a worker stopped)")),
        }
    }
    Ok(out)
}

/// The number of threads to use when the user did not say: the machine's CPUs.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_item_order_and_errors_stop_the_map() {
        let items: Vec<u32> = (0..20).collect();
        let out = parallel_map(&items, 3, &|v| Ok(v * 2), &|_, _| {}).unwrap();
        assert_eq!(out, (0..20).map(|v| v * 2).collect::<Vec<_>>());
        let e = parallel_map(
            &items,
            2,
            &|v| {
                if *v == 7 {
                    Err(anyhow!("seven"))
                } else {
                    Ok(*v)
                }
            },
            &|_, _| {},
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "seven");
    }
}
