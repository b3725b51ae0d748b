//! A channel that loses, delays (and so reorders), duplicates or silences packets: the network
//! faults of a scenario, on the in-process link and on `mammoth serve`'s sockets alike.

use std::collections::VecDeque;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// What the channel does to packets.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkFaults {
    /// Probability that a packet is lost.
    pub loss: f64,
    /// Each packet is delayed uniformly in [0, jitter] (s), so packets can arrive out of order.
    pub jitter: f64,
    /// Probability that a packet arrives twice.
    pub duplicate: f64,
    /// Windows [start, end) (s) in which the link carries nothing.
    pub silences: Vec<(f64, f64)>,
    /// Until when the loss and jitter last (s); `None` for ever.
    pub loss_until: Option<f64>,
}

impl LinkFaults {
    /// Whether the link carries nothing at `t`.
    pub fn silent(&self, t: f64) -> bool {
        self.silences.iter().any(|&(a, b)| (a..b).contains(&t))
    }

    fn lossy(&self, t: f64) -> bool {
        self.loss_until.is_none_or(|end| t < end)
    }
}

/// Packets on their way, ordered by arrival.
#[derive(Clone, Debug)]
pub struct Channel<T> {
    in_flight: VecDeque<(f64, T)>,
}

impl<T> Default for Channel<T> {
    fn default() -> Self {
        Self {
            in_flight: VecDeque::new(),
        }
    }
}

impl<T: Clone> Channel<T> {
    /// Send `item` at `now` through `faults`.
    pub fn send(&mut self, faults: &LinkFaults, rng: &mut ChaCha8Rng, now: f64, item: T) {
        let lossy = faults.lossy(now);
        if faults.silent(now) || (lossy && faults.loss > 0.0 && rng.random::<f64>() < faults.loss) {
            return;
        }
        let copies = if faults.duplicate > 0.0 && rng.random::<f64>() < faults.duplicate {
            2
        } else {
            1
        };
        for _ in 0..copies {
            let delay = if lossy && faults.jitter > 0.0 {
                rng.random::<f64>() * faults.jitter
            } else {
                0.0
            };
            let arrival = now + delay;
            let at = self.in_flight.partition_point(|(t, _)| *t <= arrival);
            self.in_flight.insert(at, (arrival, item.clone()));
        }
    }

    /// The next item that has arrived by `t`.
    pub fn receive(&mut self, t: f64) -> Option<T> {
        match self.in_flight.front() {
            Some((arrival, _)) if *arrival <= t => self.in_flight.pop_front().map(|(_, x)| x),
            _ => None,
        }
    }

    /// When the next item arrives.
    pub fn next_arrival(&self) -> Option<f64> {
        self.in_flight.front().map(|(t, _)| *t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn loss_jitter_and_silence_do_what_they_say() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut c = Channel::default();
        let faults = LinkFaults {
            loss: 0.2,
            jitter: 0.05,
            silences: vec![(10.0, 11.0)],
            ..LinkFaults::default()
        };
        for k in 0..10_000 {
            c.send(&faults, &mut rng, k as f64 * 0.001, k);
        }
        let mut got = Vec::new();
        while let Some(x) = c.receive(100.0) {
            got.push(x);
        }
        let share = got.len() as f64 / 10_000.0;
        assert!((share - 0.8).abs() < 0.02, "{share}");
        assert!(got.windows(2).any(|w| w[1] < w[0]), "jitter reorders");
        let silent = LinkFaults {
            silences: vec![(0.0, 1.0)],
            ..LinkFaults::default()
        };
        c.send(&silent, &mut rng, 0.5, 1);
        assert_eq!(c.receive(10.0), None);
    }
}
