//! Prometheus metrics in the text exposition format, kept by hand: a few
//! counters and histograms do not need a metrics framework.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;

/// Buckets of the simulation wall-time histogram (s).
const SIM_BUCKETS_S: &[f64] = &[
    0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 120.0,
];
/// Buckets of the queue-wait histogram (s): from a job's submission to
/// the start of its run.
const WAIT_BUCKETS_S: &[f64] = &[
    0.001, 0.005, 0.01, 0.05, 0.1, 0.5, 1.0, 5.0, 10.0, 30.0, 60.0, 300.0, 900.0, 3600.0,
];
/// The lanes every queue-wait histogram is written for.
const LANES: &[&str] = &["ride", "check"];
/// Buckets of the HTTP latency histogram (s).
const HTTP_BUCKETS_S: &[f64] = &[
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 10.0, 60.0,
];

#[derive(Debug, Clone, Default)]
struct Histogram {
    counts: Vec<u64>,
    sum: f64,
    count: u64,
}

impl Histogram {
    fn observe(&mut self, buckets: &[f64], x: f64) {
        if self.counts.len() != buckets.len() {
            self.counts = vec![0; buckets.len()];
        }
        for (c, &b) in self.counts.iter_mut().zip(buckets) {
            if x <= b {
                *c += 1;
            }
        }
        self.sum += x;
        self.count += 1;
    }

    fn render(&self, out: &mut String, name: &str, labels: &str, buckets: &[f64]) {
        let sep = if labels.is_empty() { "" } else { "," };
        for (i, b) in buckets.iter().enumerate() {
            let c = self.counts.get(i).copied().unwrap_or(0);
            let _ = writeln!(out, "{name}_bucket{{{labels}{sep}le=\"{b}\"}} {c}");
        }
        let _ = writeln!(
            out,
            "{name}_bucket{{{labels}{sep}le=\"+Inf\"}} {}",
            self.count
        );
        let braces = if labels.is_empty() {
            String::new()
        } else {
            format!("{{{labels}}}")
        };
        let _ = writeln!(out, "{name}_sum{braces} {}", self.sum);
        let _ = writeln!(out, "{name}_count{braces} {}", self.count);
    }
}

#[derive(Debug, Default)]
struct Inner {
    /// (kind, final status) -> count.
    finished: BTreeMap<(String, &'static str), u64>,
    /// kind -> wall time of each finished simulation.
    sim_s: BTreeMap<String, Histogram>,
    /// Simulated ride time, summed (s).
    ride_s_total: f64,
    /// Runs stopped because their lease was lost, by kind.
    leases_lost: BTreeMap<String, u64>,
    /// (method, route, status) -> count.
    requests: BTreeMap<(String, String, u16), u64>,
    /// (method, route) -> latency.
    latency: BTreeMap<(String, String), Histogram>,
    /// lane -> time from submission to the start of each run.
    wait: BTreeMap<String, Histogram>,
}

/// The job kinds every job-duration histogram is written for.
pub const JOB_KINDS: &[&str] = &["simulation", "check"];

/// Numbers that only this process knows; the gauges that storage and the
/// queue know are passed to [`Metrics::render`].
#[derive(Debug, Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
}

/// The gauges read at scrape time.
pub struct Gauges {
    pub jobs_by_status: Vec<(&'static str, i64)>,
    pub queue_depth: usize,
    pub queue_capacity: usize,
    pub workers: usize,
    pub workers_busy: usize,
    /// Quiet connections closed to make room for new ones (`clients.rs`).
    pub connections_closed_for_room: u64,
    /// Storage writes are failing (a full disk among the causes).
    pub storage_degraded: bool,
}

impl Metrics {
    fn with<T>(&self, f: impl FnOnce(&mut Inner) -> T) -> T {
        let mut g = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        f(&mut g)
    }

    /// A job that reached a final state after running for `wall_s`.
    pub fn job_finished(&self, kind: &str, status: &'static str, wall_s: f64, ride_s: f64) {
        self.with(|m| {
            *m.finished.entry((kind.to_string(), status)).or_default() += 1;
            m.sim_s
                .entry(kind.to_string())
                .or_default()
                .observe(SIM_BUCKETS_S, wall_s);
            m.ride_s_total += ride_s;
        });
    }

    /// A job of `lane` started running `wait_s` after it was submitted.
    pub fn job_started(&self, lane: &str, wait_s: f64) {
        self.with(|m| {
            m.wait
                .entry(lane.to_string())
                .or_default()
                .observe(WAIT_BUCKETS_S, wait_s)
        });
    }

    /// A run of a job of `kind` stopped because this instance no longer
    /// held its lease (the job went on or ended elsewhere; counted there).
    pub fn lease_lost(&self, kind: &str) {
        self.with(|m| *m.leases_lost.entry(kind.to_string()).or_default() += 1);
    }

    /// Mean wall time of the finished jobs of `kind` (s), if any finished.
    pub fn mean_job_s(&self, kind: &str) -> Option<f64> {
        self.with(|m| {
            m.sim_s
                .get(kind)
                .filter(|h| h.count > 0)
                .map(|h| h.sum / h.count as f64)
        })
    }

    /// One answered request; `route` is the matched route template.
    pub fn request(&self, method: &str, route: &str, status: u16, latency_s: f64) {
        self.with(|m| {
            *m.requests
                .entry((method.to_string(), route.to_string(), status))
                .or_default() += 1;
            m.latency
                .entry((method.to_string(), route.to_string()))
                .or_default()
                .observe(HTTP_BUCKETS_S, latency_s);
        });
    }

    /// The exposition text.
    pub fn render(&self, g: &Gauges) -> String {
        let mut out = String::new();
        render_gauges(&mut out, g);
        render_process(&mut out, &Process::read());
        self.with(|m| {
            m.render_jobs(&mut out);
            m.render_http(&mut out);
        });
        out
    }
}

/// The build, and the gauges read at scrape time: jobs in storage, the
/// queue, the workers and the connections closed for room.
fn render_gauges(out: &mut String, g: &Gauges) {
    let _ = write!(
        out,
        "# HELP slidecheck_build_info The running build.\n# TYPE slidecheck_build_info gauge\nslidecheck_build_info{{version=\"{}\"}} 1\n",
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(
        "# HELP slidecheck_jobs Jobs in storage by status.\n# TYPE slidecheck_jobs gauge\n",
    );
    for (status, n) in &g.jobs_by_status {
        let _ = writeln!(out, "slidecheck_jobs{{status=\"{status}\"}} {n}");
    }
    let _ = write!(
        out,
        "# HELP slidecheck_queue_depth Jobs waiting for a worker.\n# TYPE slidecheck_queue_depth gauge\nslidecheck_queue_depth {}\n\
         # HELP slidecheck_queue_capacity Jobs that may wait before submissions get 429.\n# TYPE slidecheck_queue_capacity gauge\nslidecheck_queue_capacity {}\n\
         # HELP slidecheck_workers Worker threads.\n# TYPE slidecheck_workers gauge\nslidecheck_workers {}\n\
         # HELP slidecheck_workers_busy Worker threads running a job.\n# TYPE slidecheck_workers_busy gauge\nslidecheck_workers_busy {}\n\
         # HELP slidecheck_connections_closed_for_room_total Quiet connections (idle, or still sending their headers) closed to make room for a new one at a connection cap.\n# TYPE slidecheck_connections_closed_for_room_total counter\nslidecheck_connections_closed_for_room_total {}\n\
         # HELP slidecheck_storage_degraded 1 while storage writes fail (a full disk among the causes; /healthz says why), else 0.\n# TYPE slidecheck_storage_degraded gauge\nslidecheck_storage_degraded {}\n",
        g.queue_depth,
        g.queue_capacity,
        g.workers,
        g.workers_busy,
        g.connections_closed_for_room,
        u8::from(g.storage_degraded)
    );
}

/// What the kernel says of this process (Linux; elsewhere nothing): the
/// figures of the Prometheus client libraries' process collector, under
/// their names.
#[derive(Debug, Default, PartialEq)]
struct Process {
    cpu_seconds: Option<f64>,
    resident_bytes: Option<u64>,
    virtual_bytes: Option<u64>,
    open_fds: Option<u64>,
    max_fds: Option<u64>,
    start_time_seconds: Option<f64>,
}

impl Process {
    fn read() -> Process {
        #[cfg(target_os = "linux")]
        {
            Self::from_proc(
                std::fs::read_to_string("/proc/self/stat").ok().as_deref(),
                std::fs::read_to_string("/proc/stat").ok().as_deref(),
                std::fs::read_dir("/proc/self/fd")
                    .ok()
                    .map(|d| d.count() as u64),
            )
        }
        #[cfg(not(target_os = "linux"))]
        Process::default()
    }

    /// From `/proc/self/stat` (utime, stime, starttime in clock ticks;
    /// vsize in bytes; rss in pages), `/proc/stat`'s `btime` (the boot,
    /// Unix seconds) and the count of `/proc/self/fd`.
    #[cfg(target_os = "linux")]
    fn from_proc(stat: Option<&str>, system: Option<&str>, fds: Option<u64>) -> Process {
        // SAFETY: sysconf and getrlimit only read system settings.
        let (ticks, page, max_fds) = unsafe {
            let mut lim = libc::rlimit {
                rlim_cur: 0,
                rlim_max: 0,
            };
            let max = (libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) == 0).then_some(lim.rlim_cur);
            (
                libc::sysconf(libc::_SC_CLK_TCK) as f64,
                libc::sysconf(libc::_SC_PAGESIZE) as u64,
                max,
            )
        };
        // The fields after the command name, which is in parentheses and
        // may hold spaces: field 3 (state) is the first after the last ')'.
        let fields: Vec<&str> = stat
            .and_then(|s| s.rsplit_once(')'))
            .map(|(_, rest)| rest.split_whitespace().collect())
            .unwrap_or_default();
        let field = |n: usize| fields.get(n - 3).and_then(|v| v.parse::<u64>().ok());
        let boot = system.and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("btime "))
                .and_then(|v| v.trim().parse::<f64>().ok())
        });
        let valid = ticks > 0.0;
        Process {
            cpu_seconds: field(14)
                .zip(field(15))
                .filter(|_| valid)
                .map(|(u, s)| (u + s) as f64 / ticks),
            resident_bytes: field(24).map(|p| p * page),
            virtual_bytes: field(23),
            open_fds: fds,
            max_fds,
            start_time_seconds: boot
                .zip(field(22))
                .filter(|_| valid)
                .map(|(b, t)| b + t as f64 / ticks),
        }
    }
}

/// The process figures that could be read.
fn render_process(out: &mut String, p: &Process) {
    let mut one = |name: &str, kind: &str, help: &str, v: Option<String>| {
        if let Some(v) = v {
            let _ = write!(
                out,
                "# HELP {name} {help}\n# TYPE {name} {kind}\n{name} {v}\n"
            );
        }
    };
    one(
        "process_cpu_seconds_total",
        "counter",
        "User and system CPU time spent, in seconds.",
        p.cpu_seconds.map(|v| v.to_string()),
    );
    one(
        "process_resident_memory_bytes",
        "gauge",
        "Resident memory size in bytes.",
        p.resident_bytes.map(|v| v.to_string()),
    );
    one(
        "process_virtual_memory_bytes",
        "gauge",
        "Virtual memory size in bytes.",
        p.virtual_bytes.map(|v| v.to_string()),
    );
    one(
        "process_open_fds",
        "gauge",
        "Open file descriptors.",
        p.open_fds.map(|v| v.to_string()),
    );
    one(
        "process_max_fds",
        "gauge",
        "The most file descriptors the process may open.",
        p.max_fds.map(|v| v.to_string()),
    );
    one(
        "process_start_time_seconds",
        "gauge",
        "Start time of the process since the Unix epoch, in seconds.",
        p.start_time_seconds.map(|v| v.to_string()),
    );
}

impl Inner {
    /// The job counters and histograms: jobs finished and leases lost by
    /// kind, the job durations (under both names) and the ride time
    /// simulated.
    fn render_jobs(&self, out: &mut String) {
        out.push_str("# HELP slidecheck_jobs_finished_total Jobs that ended, by kind and status.\n# TYPE slidecheck_jobs_finished_total counter\n");
        for ((kind, status), n) in &self.finished {
            let _ = writeln!(
                out,
                "slidecheck_jobs_finished_total{{kind=\"{kind}\",status=\"{status}\"}} {n}"
            );
        }
        out.push_str("# HELP slidecheck_leases_lost_total Runs stopped because another instance took their job over, by kind.\n# TYPE slidecheck_leases_lost_total counter\n");
        for (kind, n) in &self.leases_lost {
            let _ = writeln!(out, "slidecheck_leases_lost_total{{kind=\"{kind}\"}} {n}");
        }
        // Every kind, run or not, under the Prometheus name; and under
        // the name the service first gave it (kept for dashboards).
        out.push_str("# HELP slidecheck_job_duration_seconds Wall time of each job run, by kind.\n# TYPE slidecheck_job_duration_seconds histogram\n");
        let empty = Histogram::default();
        for kind in JOB_KINDS {
            self.sim_s.get(*kind).unwrap_or(&empty).render(
                out,
                "slidecheck_job_duration_seconds",
                &format!("kind=\"{kind}\""),
                SIM_BUCKETS_S,
            );
        }
        out.push_str("# HELP slidecheck_simulation_seconds Wall time of each job run (the earlier name of slidecheck_job_duration_seconds).\n# TYPE slidecheck_simulation_seconds histogram\n");
        for (kind, h) in &self.sim_s {
            h.render(
                out,
                "slidecheck_simulation_seconds",
                &format!("kind=\"{kind}\""),
                SIM_BUCKETS_S,
            );
        }
        out.push_str("# HELP slidecheck_queue_wait_seconds Time from a job's submission to the start of its run, by lane (ride or check).\n# TYPE slidecheck_queue_wait_seconds histogram\n");
        for lane in LANES {
            self.wait.get(*lane).unwrap_or(&empty).render(
                out,
                "slidecheck_queue_wait_seconds",
                &format!("lane=\"{lane}\""),
                WAIT_BUCKETS_S,
            );
        }
        let _ = write!(
            out,
            "# HELP slidecheck_simulated_ride_seconds_total Ride time simulated.\n# TYPE slidecheck_simulated_ride_seconds_total counter\nslidecheck_simulated_ride_seconds_total {}\n",
            self.ride_s_total
        );
    }

    /// The request counters and latency histograms, by method and route.
    fn render_http(&self, out: &mut String) {
        out.push_str("# HELP slidecheck_http_requests_total Requests answered.\n# TYPE slidecheck_http_requests_total counter\n");
        for ((method, route, status), n) in &self.requests {
            let _ = writeln!(
                out,
                "slidecheck_http_requests_total{{method=\"{method}\",route=\"{route}\",status=\"{status}\"}} {n}"
            );
        }
        out.push_str("# HELP slidecheck_http_request_duration_seconds Time to answer a request.\n# TYPE slidecheck_http_request_duration_seconds histogram\n");
        for ((method, route), h) in &self.latency {
            h.render(
                out,
                "slidecheck_http_request_duration_seconds",
                &format!("method=\"{method}\",route=\"{route}\""),
                HTTP_BUCKETS_S,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_cumulative() {
        let m = Metrics::default();
        m.request("GET", "/healthz", 200, 0.0007);
        m.request("GET", "/healthz", 200, 0.02);
        let text = m.render(&Gauges {
            jobs_by_status: vec![("queued", 3)],
            queue_depth: 3,
            queue_capacity: 8,
            workers: 2,
            workers_busy: 1,
            connections_closed_for_room: 5,
            storage_degraded: true,
        });
        assert!(text.contains("slidecheck_connections_closed_for_room_total 5"));
        assert!(text.contains("slidecheck_storage_degraded 1"));
        assert!(text.contains("slidecheck_jobs{status=\"queued\"} 3"));
        assert!(text.contains("slidecheck_http_request_duration_seconds_bucket{method=\"GET\",route=\"/healthz\",le=\"0.0005\"} 0"));
        assert!(text.contains("slidecheck_http_request_duration_seconds_bucket{method=\"GET\",route=\"/healthz\",le=\"0.001\"} 1"));
        assert!(text.contains("slidecheck_http_request_duration_seconds_bucket{method=\"GET\",route=\"/healthz\",le=\"+Inf\"} 2"));
        assert!(text.contains(
            "slidecheck_http_requests_total{method=\"GET\",route=\"/healthz\",status=\"200\"} 2"
        ));
    }

    /// Each lane's wait histogram is written whether or not a job waited
    /// in it, with its observations where one did.
    #[test]
    fn queue_waits_by_lane() {
        let m = Metrics::default();
        m.job_started("ride", 0.004);
        m.job_started("ride", 2.0);
        let text = m.render(&Gauges {
            jobs_by_status: vec![],
            queue_depth: 0,
            queue_capacity: 8,
            workers: 2,
            workers_busy: 0,
            connections_closed_for_room: 0,
            storage_degraded: false,
        });
        assert!(
            text.contains("slidecheck_queue_wait_seconds_bucket{lane=\"ride\",le=\"0.005\"} 1")
        );
        assert!(text.contains("slidecheck_queue_wait_seconds_bucket{lane=\"ride\",le=\"5\"} 2"));
        assert!(text.contains("slidecheck_queue_wait_seconds_count{lane=\"ride\"} 2"));
        assert!(text.contains("slidecheck_queue_wait_seconds_count{lane=\"check\"} 0"));
        assert!(text.contains("slidecheck_storage_degraded 0"));
    }

    /// `/proc/self/stat` read by field, a command name with spaces and a
    /// parenthesis included: CPU from utime + stime, the start from the
    /// boot time and starttime, the resident size from pages.
    #[cfg(target_os = "linux")]
    #[test]
    fn process_figures_from_proc() {
        let ticks = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as u64;
        // Fields 3.. after "(name)": state ppid pgrp session tty tpgid flags
        // minflt cminflt majflt cmajflt utime(14) stime(15) cutime cstime
        // priority nice threads itrealvalue starttime(22) vsize(23) rss(24).
        let stat = "42 (a (b) c) S 1 42 42 0 -1 4194560 100 0 0 0 250 150 0 0 20 0 5 0 1000 123456789 300 18446744073709551615";
        let p = Process::from_proc(Some(stat), Some("cpu 1 2 3\nbtime 1700000000\n"), Some(9));
        assert_eq!(p.cpu_seconds, Some(400.0 / ticks));
        assert_eq!(p.start_time_seconds, Some(1_700_000_000.0 + 1000.0 / ticks));
        assert_eq!(p.resident_bytes, Some(300 * page));
        assert_eq!(p.virtual_bytes, Some(123_456_789));
        assert_eq!(p.open_fds, Some(9));
        let live = Process::read();
        assert!(live.resident_bytes.is_some_and(|b| b > 1 << 20), "{live:?}");
        assert!(live.open_fds.is_some_and(|n| n >= 3), "{live:?}");
        assert!(
            live.max_fds
                .is_some_and(|n| n >= live.open_fds.unwrap_or(0)),
            "{live:?}"
        );
        let mut out = String::new();
        render_process(&mut out, &live);
        for name in [
            "process_cpu_seconds_total",
            "process_resident_memory_bytes",
            "process_open_fds",
            "process_max_fds",
            "process_start_time_seconds",
        ] {
            assert!(out.contains(&format!("# TYPE {name} ")), "{name}: {out}");
        }
    }
}
