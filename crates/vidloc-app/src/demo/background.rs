//! A rayon pool for work that should only use the CPU time the foreground leaves idle.
//!
//! Why: the demo's network training keeps about 1.35 of two cores busy (its main thread's serial
//! steps leave the workers waiting), and the SCoRe Forest needs none of the networks. Run beside
//! a scene's training in this pool, whose threads run at the lowest priority (nice 19), the
//! forest fills those idle cycles instead of running after the training. Measured on the demo's
//! aliased scene: a 3-epoch VidLoc head training and the forest's training took 44.8 s + 44.8 s
//! one after the other and 73.9 s side by side, the head as fast as alone (42.6 s), the forest
//! file identical but for its recorded training time.
//!
//! Lowering the priority is best effort: where it is refused (or off Linux) the pool still runs,
//! at normal priority.

use rayon::{ThreadPool, ThreadPoolBuilder};

/// A pool of one thread per core whose threads run at the lowest priority, and on which no
/// progress bar is drawn (the foreground draws its own).
pub(crate) fn background_pool() -> Result<ThreadPool, rayon::ThreadPoolBuildError> {
    ThreadPoolBuilder::new()
        .num_threads(rayon::current_num_threads())
        .thread_name(|i| format!("vidloc-background-{i}"))
        .start_handler(|_| {
            lowest_priority();
            vidloc_data::progress::hide_on_this_thread();
        })
        .build()
}

/// Nice 19 for the calling thread (Linux's nice value is per thread).
fn lowest_priority() {
    #[cfg(target_os = "linux")]
    {
        // Best effort: a refusal leaves the thread at its priority.
        let _ = rustix::process::setpriority_process(Some(rustix::thread::gettid()), 19);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pool_runs_work_and_its_threads_are_niced() {
        let pool = background_pool().unwrap();
        let sum: u64 = pool.install(|| {
            use rayon::prelude::*;
            (1..=100u64).into_par_iter().sum()
        });
        assert_eq!(sum, 5050);
        #[cfg(target_os = "linux")]
        {
            let nice = pool.install(|| rustix::process::getpriority_process(Some(rustix::thread::gettid())));
            assert_eq!(nice.unwrap(), 19);
        }
    }
}
