//! The robot loop's thread made real-time, at the edge of the robot run: SCHED_FIFO at the
//! configured priority, memory locked, optionally pinned to a CPU — what UR's own client library
//! asks of the system — so that other work on the PC cannot delay the 500 Hz commands. Each part
//! is asked for separately and may be refused (no `CAP_SYS_NICE` or rtprio limit, no memlock
//! limit); a refusal is a warning and the run goes on with what it got, which [`Granted`] says.
//! The [`RealtimeGuard`] puts the thread back as it was when the run ends.
//!
//! Only the calling thread changes: threads started before it (the recorder's writer) keep
//! their normal priority, so the loop never competes with its own recording for a core.

use crate::robot::config::Realtime;

/// What the system granted, part by part (`Err`: the system's refusal, in words).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Granted {
    /// `None`: not asked for (`enabled = false`).
    pub scheduler: Option<Result<u32, String>>,
    pub memory_locked: Option<Result<(), String>>,
    pub cpu: Option<Result<u32, String>>,
}

impl Granted {
    /// Whether everything asked for was granted.
    pub fn complete(&self) -> bool {
        [
            self.scheduler.as_ref().map(|r| r.is_ok()),
            self.memory_locked.as_ref().map(|r| r.is_ok()),
            self.cpu.as_ref().map(|r| r.is_ok()),
        ]
        .into_iter()
        .all(|granted| granted != Some(false))
    }
}

impl std::fmt::Display for Granted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Some(scheduler) = &self.scheduler else {
            return f.write_str(
                "real-time: off (`[realtime] enabled = false`): the loop runs at normal priority",
            );
        };
        match scheduler {
            Ok(priority) => write!(f, "real-time: SCHED_FIFO priority {priority}")?,
            Err(why) => write!(
                f,
                "real-time: SCHED_FIFO refused ({why}), the loop runs at normal priority"
            )?,
        }
        match &self.memory_locked {
            Some(Ok(())) => f.write_str("; memory locked")?,
            Some(Err(why)) => write!(f, "; memory not locked ({why})")?,
            None => f.write_str("; memory not locked (`lock_memory = false`)")?,
        }
        match &self.cpu {
            Some(Ok(cpu)) => write!(f, "; pinned to CPU {cpu}"),
            Some(Err(why)) => write!(f, "; not pinned ({why})"),
            None => f.write_str("; not pinned"),
        }
    }
}

/// Restores the thread's scheduling, memory locking and CPU mask when dropped.
pub struct RealtimeGuard {
    granted: Granted,
    #[cfg(unix)]
    previous: platform::Previous,
}

impl RealtimeGuard {
    pub fn granted(&self) -> &Granted {
        &self.granted
    }
}

/// Asks for what `settings` name, for the calling thread.
pub fn make_realtime(settings: &Realtime) -> RealtimeGuard {
    if !settings.enabled {
        return RealtimeGuard {
            granted: Granted {
                scheduler: None,
                memory_locked: None,
                cpu: None,
            },
            #[cfg(unix)]
            previous: platform::Previous::nothing(),
        };
    }
    #[cfg(unix)]
    {
        let (granted, previous) = platform::apply(settings);
        RealtimeGuard { granted, previous }
    }
    #[cfg(not(unix))]
    {
        let unsupported = || Err("not supported on this platform".to_owned());
        RealtimeGuard {
            granted: Granted {
                scheduler: Some(unsupported()),
                memory_locked: settings.lock_memory.then(unsupported),
                cpu: settings.cpu.map(|_| unsupported()),
            },
        }
    }
}

#[cfg(unix)]
impl Drop for RealtimeGuard {
    fn drop(&mut self) {
        platform::restore(&self.previous);
    }
}

#[cfg(unix)]
mod platform {
    use super::Granted;
    use crate::robot::config::Realtime;

    /// The thread as it was before: what to put back.
    pub(super) struct Previous {
        scheduler: Option<(libc::c_int, libc::sched_param)>,
        unlock_memory: bool,
        #[cfg(target_os = "linux")]
        cpu_mask: Option<libc::cpu_set_t>,
    }

    impl Previous {
        pub(super) fn nothing() -> Previous {
            Previous {
                scheduler: None,
                unlock_memory: false,
                #[cfg(target_os = "linux")]
                cpu_mask: None,
            }
        }
    }

    fn last_error() -> String {
        std::io::Error::last_os_error().to_string()
    }

    pub(super) fn apply(settings: &Realtime) -> (Granted, Previous) {
        let mut previous = Previous::nothing();
        // SAFETY (all calls below): plain libc calls on the calling thread (pid 0) with
        // initialised arguments; each result is checked.
        let scheduler = unsafe {
            let policy = libc::sched_getscheduler(0);
            let mut param: libc::sched_param = std::mem::zeroed();
            let had = policy >= 0 && libc::sched_getparam(0, &mut param) == 0;
            let wanted = libc::sched_param {
                sched_priority: settings.priority as libc::c_int,
            };
            if libc::sched_setscheduler(0, libc::SCHED_FIFO, &wanted) == 0 {
                if had {
                    previous.scheduler = Some((policy, param));
                }
                Ok(settings.priority)
            } else {
                Err(last_error())
            }
        };
        // The pages mapped now (the loop's code, stack, trajectory and the recorder's ring):
        // the loop allocates nothing afterwards. Not MCL_FUTURE: under a finite memlock limit
        // it would turn a later allocation of the writer's into an abort.
        let memory_locked = settings.lock_memory.then(|| unsafe {
            if libc::mlockall(libc::MCL_CURRENT) == 0 {
                previous.unlock_memory = true;
                Ok(())
            } else {
                Err(last_error())
            }
        });
        let cpu = settings.cpu.map(|cpu| pin(cpu, &mut previous));
        (
            Granted {
                scheduler: Some(scheduler),
                memory_locked,
                cpu,
            },
            previous,
        )
    }

    #[cfg(target_os = "linux")]
    fn pin(cpu: u32, previous: &mut Previous) -> Result<u32, String> {
        let size = std::mem::size_of::<libc::cpu_set_t>();
        if cpu as usize >= 8 * size {
            return Err(format!("CPU {cpu} is beyond the system's CPU set"));
        }
        // SAFETY: as above; the sets are zero-initialised plain data.
        unsafe {
            let mut before: libc::cpu_set_t = std::mem::zeroed();
            let had = libc::sched_getaffinity(0, size, &mut before) == 0;
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu as usize, &mut set);
            if libc::sched_setaffinity(0, size, &set) == 0 {
                if had {
                    previous.cpu_mask = Some(before);
                }
                Ok(cpu)
            } else {
                Err(last_error())
            }
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn pin(_cpu: u32, _previous: &mut Previous) -> Result<u32, String> {
        Err("CPU pinning is supported on Linux only".to_owned())
    }

    pub(super) fn restore(previous: &Previous) {
        // SAFETY: as in `apply`; failures leave the thread as the run had it, which ends soon.
        unsafe {
            if let Some((policy, param)) = previous.scheduler {
                libc::sched_setscheduler(0, policy, &param);
            }
            if previous.unlock_memory {
                libc::munlockall();
            }
            #[cfg(target_os = "linux")]
            if let Some(mask) = previous.cpu_mask {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mask);
            }
        }
    }

    /// The calling thread's scheduling policy and priority, for tests.
    #[cfg(test)]
    pub(super) fn current() -> (libc::c_int, libc::c_int) {
        // SAFETY: as above.
        unsafe {
            let mut param: libc::sched_param = std::mem::zeroed();
            libc::sched_getparam(0, &mut param);
            (libc::sched_getscheduler(0), param.sched_priority)
        }
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    /// On a thread of its own (the test thread is left alone): what the report says it got is
    /// what the thread has — SCHED_FIFO at the priority when granted, the old policy when
    /// refused — and dropping the guard puts the old policy back.
    #[test]
    fn the_report_says_what_the_thread_got_and_the_guard_restores_it() {
        std::thread::spawn(|| {
            let before = platform::current();
            let settings = Realtime {
                enabled: true,
                priority: 12,
                lock_memory: false,
                cpu: Some(0),
            };
            let guard = make_realtime(&settings);
            let granted = guard.granted().clone();
            match &granted.scheduler {
                Some(Ok(priority)) => {
                    assert_eq!(*priority, 12);
                    assert_eq!(platform::current(), (libc::SCHED_FIFO, 12));
                    assert!(
                        granted
                            .to_string()
                            .starts_with("real-time: SCHED_FIFO priority 12")
                    );
                }
                Some(Err(why)) => {
                    assert_eq!(platform::current(), before);
                    assert!(granted.to_string().contains(why.as_str()), "{granted}");
                    assert!(!granted.complete());
                }
                None => panic!("asked for, so reported"),
            }
            assert_eq!(granted.memory_locked, None);
            assert!(
                granted
                    .to_string()
                    .contains("memory not locked (`lock_memory = false`)")
            );
            drop(guard);
            assert_eq!(platform::current(), before);
        })
        .join()
        .expect("the test thread");
    }

    /// Off asks for nothing and says so.
    #[test]
    fn off_asks_for_nothing() {
        let guard = make_realtime(&Realtime {
            enabled: false,
            ..Realtime::default()
        });
        assert_eq!(
            guard.granted(),
            &Granted {
                scheduler: None,
                memory_locked: None,
                cpu: None
            }
        );
        assert!(guard.granted().complete());
        assert!(guard.granted().to_string().contains("off"));
    }
}
