//! `mammoth serve`: the twin as stand-in hardware on UDP (docs/protocol.md). Three sockets on
//! consecutive ports (rotary manager, linear manager, sensor stream); the twin runs at real time
//! times a speed factor; a scenario's faults, link faults included, strike on the server side.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mammoth_control::assembler::SequenceFilter;
use mammoth_control::link_stats::LinkStats;
use mammoth_control::protocol::{Body, Kind, MAX_PACKET, Packet, decode, encode};
use mammoth_control::udp_link::endpoints;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hardware::bus::HardwareBus;
use crate::hardware::faults::FaultSchedule;
use crate::hardware::lossy_channel::{Channel, LinkFaults};

/// What a run of the server did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServeReport {
    /// The twin's true body pose at the end.
    pub final_pose: mammoth_kinematics::BodyPose,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Wall time taken (s).
    pub wall_time: f64,
    /// Counters of the packets the server received and sent.
    pub stats: LinkStats,
}

/// The server.
pub struct HardwareServer {
    bus: HardwareBus,
    sockets: [UdpSocket; 3],
    client: Option<SocketAddr>,
    filter: SequenceFilter,
    stats: LinkStats,
    link: LinkFaults,
    rng: ChaCha8Rng,
    incoming: Channel<Packet>,
    outgoing: Channel<(usize, Packet)>,
    schedule: FaultSchedule,
    produced: Vec<Packet>,
}

/// Which endpoint sends a message.
fn endpoint_of(kind: Kind) -> usize {
    match kind {
        Kind::RotaryWrite | Kind::RotaryMobility | Kind::RotaryStatus => 0,
        Kind::LinearCommand | Kind::LinearState => 1,
        _ => 2,
    }
}

impl HardwareServer {
    /// Bind the three endpoints, the rotary manager at `addr` (port 0 picks free ports).
    pub fn bind(
        bus: HardwareBus,
        addr: SocketAddr,
        schedule: FaultSchedule,
        seed: u64,
    ) -> std::io::Result<Self> {
        let sockets = if addr.port() == 0 {
            Self::bind_free(addr)?
        } else {
            let [a, b, c] = endpoints(addr);
            [
                UdpSocket::bind(a)?,
                UdpSocket::bind(b)?,
                UdpSocket::bind(c)?,
            ]
        };
        for s in &sockets {
            s.set_nonblocking(true)?;
        }
        Ok(Self {
            bus,
            sockets,
            client: None,
            filter: SequenceFilter::default(),
            stats: LinkStats::default(),
            link: LinkFaults::default(),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5E4E),
            incoming: Channel::default(),
            outgoing: Channel::default(),
            schedule,
            produced: Vec::new(),
        })
    }

    /// Three consecutive free ports.
    fn bind_free(addr: SocketAddr) -> std::io::Result<[UdpSocket; 3]> {
        for _ in 0..64 {
            let first = UdpSocket::bind(addr)?;
            let base = first.local_addr()?;
            let [_, b, c] = endpoints(base);
            if let (Ok(second), Ok(third)) = (UdpSocket::bind(b), UdpSocket::bind(c)) {
                return Ok([first, second, third]);
            }
        }
        Err(std::io::Error::new(
            ErrorKind::AddrInUse,
            "no three consecutive free ports",
        ))
    }

    /// The rotary manager's address (the linear manager and sensors are on the next ports).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.sockets[0].local_addr()
    }

    /// The managers and the twin.
    pub fn bus(&self) -> &HardwareBus {
        &self.bus
    }

    /// Take what has arrived on the sockets.
    fn poll(&mut self) -> std::io::Result<()> {
        let now = self.bus.time();
        let mut buffer = [0u8; MAX_PACKET + 64];
        for socket in &self.sockets {
            loop {
                match socket.recv_from(&mut buffer) {
                    Ok((n, from)) => match decode(&buffer[..n]) {
                        Ok(p) if matches!(p.body, Body::Subscribe) => self.client = Some(from),
                        Ok(p) if Some(from) == self.client || self.client.is_none() => {
                            self.client = Some(from);
                            self.incoming.send(&self.link, &mut self.rng, now, p);
                        }
                        // Someone else's commands: refused.
                        Ok(_) | Err(_) => self.stats.corrupt += 1,
                    },
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                    Err(e) => return Err(e),
                }
            }
        }
        while let Some(p) = self.incoming.receive(now) {
            if self
                .filter
                .admit(p.body.kind(), p.sequence, &mut self.stats)
            {
                self.bus.deliver(&p);
            }
        }
        Ok(())
    }

    /// Send what is due.
    fn flush(&mut self) -> std::io::Result<()> {
        let now = self.bus.time();
        while let Some((endpoint, p)) = self.outgoing.receive(now) {
            let Some(client) = self.client else {
                continue;
            };
            match self.sockets[endpoint].send_to(&encode(&p), client) {
                Ok(_) => self.stats.sent += 1,
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::ConnectionRefused
                    ) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// Run at `speed` times real time until the simulated time reaches `until` (s), `stop` is
    /// set, or (with `idle_exit`) no command has come for that long (s) after the first.
    pub fn run(
        &mut self,
        speed: f64,
        until: Option<f64>,
        idle_exit: Option<f64>,
        stop: &AtomicBool,
    ) -> std::io::Result<ServeReport> {
        let wall = Instant::now();
        let sim0 = self.bus.time();
        let chunk = 0.01; // at most 10 ms of simulated time between looks at the sockets
        loop {
            let idle = match (idle_exit, self.bus.last_command()) {
                (Some(limit), Some(last)) => self.bus.time() - last > limit,
                _ => false,
            };
            if idle || stop.load(Ordering::Relaxed) || until.is_some_and(|u| self.bus.time() >= u) {
                break;
            }
            self.poll()?;
            let target = sim0 + wall.elapsed().as_secs_f64() * speed;
            let target = until.map_or(target, |u| target.min(u));
            let now = self.bus.time();
            if target > now {
                let to = target.min(now + chunk);
                self.schedule.apply_due(to, &mut self.bus, &mut self.link);
                self.produced.clear();
                self.bus.advance_to(to, &mut self.produced);
                for p in self.produced.drain(..) {
                    let e = endpoint_of(p.body.kind());
                    self.outgoing
                        .send(&self.link, &mut self.rng, p.stamp, (e, p));
                }
                self.flush()?;
            } else {
                std::thread::sleep(Duration::from_micros(500));
            }
        }
        Ok(ServeReport {
            final_pose: self.bus.twin().body_pose(),
            sim_time: self.bus.time(),
            wall_time: wall.elapsed().as_secs_f64(),
            stats: self.stats,
        })
    }
}
