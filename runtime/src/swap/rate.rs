//! A token bucket: at most `rate` events a second on average, `burst` at once.

use std::time::Instant;

/// A token bucket (the hot-swap service's limit on requests).
#[derive(Debug, Clone)]
pub struct RateLimit {
    rate: f64,
    burst: f64,
    tokens: f64,
    last: Option<Instant>,
}

impl RateLimit {
    /// A full bucket of `burst` tokens, refilled at `rate` a second.
    pub fn new(rate: f64, burst: f64) -> Self {
        Self {
            rate,
            burst,
            tokens: burst,
            last: None,
        }
    }

    /// Takes one token at time `now`, if there is one.
    pub fn try_take(&mut self, now: Instant) -> bool {
        if let Some(last) = self.last {
            let gained = now.saturating_duration_since(last).as_secs_f64() * self.rate;
            self.tokens = (self.tokens + gained).min(self.burst);
        }
        self.last = Some(now);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }

    /// Gives back the token just taken (it was not used).
    pub fn refund(&mut self) {
        self.tokens = (self.tokens + 1.0).min(self.burst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn allows_the_burst_then_the_rate() {
        let t0 = Instant::now();
        let mut r = RateLimit::new(20.0, 3.0);
        let taken = (0..10).filter(|_| r.try_take(t0)).count();
        assert_eq!(taken, 3, "the burst");
        assert!(!r.try_take(t0 + Duration::from_millis(10)));
        assert!(r.try_take(t0 + Duration::from_millis(60)), "one per 50 ms");
        assert!(!r.try_take(t0 + Duration::from_millis(61)));
        r.refund();
        assert!(r.try_take(t0 + Duration::from_millis(62)));
        // Over one simulated second of constant polling, about rate + burst are taken.
        let mut r = RateLimit::new(20.0, 20.0);
        let n = (0..100_000)
            .filter(|i| r.try_take(t0 + Duration::from_micros(*i * 10)))
            .count();
        assert!((39..=41).contains(&n), "{n}");
    }
}
