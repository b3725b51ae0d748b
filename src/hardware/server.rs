//! `mammoth serve`: the twin as stand-in hardware on UDP (docs/protocol.md). Four sockets on
//! consecutive ports (rotary manager, linear manager, sensor stream, depth stream); the twin runs at real time
//! times a speed factor; a scenario's faults, link faults included, strike on the server side.
//!
//! One client is in control at a time. The first valid packet (a `SUBSCRIBE` or a command) from
//! an address opens its session; the server then draws a new epoch of its own and numbers its
//! streams from 1. While the session lives (a packet from its client at least every
//! [`SESSION_TIMEOUT`] of simulated time) packets from any other address are refused and counted
//! as foreign; after that the next client may take over. The same client restarting (a new
//! epoch from the same address) is served at once: a new session. Each manager takes only its
//! own commands: a rotary write at the linear manager's port, or any reading sent to the
//! hardware, is misrouted and not acted on.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mammoth_control::assembler::Inbox;
use mammoth_control::link_stats::LinkStats;
use mammoth_control::protocol::{Endpoint, MAX_PACKET, Outbox, Packet, decode, encode, new_epoch};
use mammoth_control::udp_link::endpoints;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hardware::bus::{HardwareBus, Reading};
use crate::hardware::faults::FaultSchedule;
use crate::hardware::lossy_channel::{Channel, LinkFaults};

/// A client's session lapses after this much simulated time without a packet from it (s): more
/// than twice the client's re-subscription period.
pub const SESSION_TIMEOUT: f64 = 2.5;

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
    /// Client sessions opened.
    pub sessions: u64,
    /// Times the managers' watchdog stopped the rover.
    pub watchdog_trips: u64,
}

/// The controlling client.
#[derive(Clone, Debug)]
struct Session {
    client: SocketAddr,
    inbox: Inbox,
    last_heard: f64,
}

/// The server.
pub struct HardwareServer {
    bus: HardwareBus,
    sockets: [UdpSocket; Endpoint::ALL.len()],
    session: Option<Session>,
    sessions: u64,
    refused: Vec<SocketAddr>,
    outbox: Outbox,
    stats: LinkStats,
    link: LinkFaults,
    rng: ChaCha8Rng,
    incoming: Channel<(Endpoint, SocketAddr, Packet)>,
    outgoing: Channel<Packet>,
    schedule: FaultSchedule,
    produced: Vec<Reading>,
    watchdog_trips: u64,
    log: bool,
}

impl HardwareServer {
    /// Bind the four endpoints, the rotary manager at `addr` and the others on the next three
    /// ports (port 0 picks four consecutive free ports).
    pub fn bind(
        bus: HardwareBus,
        addr: SocketAddr,
        schedule: FaultSchedule,
        seed: u64,
    ) -> std::io::Result<Self> {
        let sockets = if addr.port() == 0 {
            Self::bind_free(addr)?
        } else {
            let [a, b, c, d] = endpoints(addr);
            [
                UdpSocket::bind(a)?,
                UdpSocket::bind(b)?,
                UdpSocket::bind(c)?,
                UdpSocket::bind(d)?,
            ]
        };
        for s in &sockets {
            s.set_nonblocking(true)?;
        }
        Ok(Self {
            bus,
            sockets,
            session: None,
            sessions: 0,
            refused: Vec::new(),
            outbox: Outbox::new(new_epoch()),
            stats: LinkStats::default(),
            link: LinkFaults::default(),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5E4E),
            incoming: Channel::default(),
            outgoing: Channel::default(),
            schedule,
            produced: Vec::new(),
            watchdog_trips: 0,
            log: false,
        })
    }

    /// Say on standard error when a client's session opens and when a second client is refused.
    pub fn with_log(mut self, log: bool) -> Self {
        self.log = log;
        self
    }

    /// Four consecutive free ports.
    fn bind_free(addr: SocketAddr) -> std::io::Result<[UdpSocket; Endpoint::ALL.len()]> {
        for _ in 0..64 {
            let first = UdpSocket::bind(addr)?;
            let base = first.local_addr()?;
            let [_, b, c, d] = endpoints(base);
            if let (Ok(second), Ok(third), Ok(fourth)) =
                (UdpSocket::bind(b), UdpSocket::bind(c), UdpSocket::bind(d))
            {
                return Ok([first, second, third, fourth]);
            }
        }
        Err(std::io::Error::new(
            ErrorKind::AddrInUse,
            "no four consecutive free ports",
        ))
    }

    /// The rotary manager's address (the linear manager, sensor and depth streams are on the
    /// next three ports).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.sockets[0].local_addr()
    }

    /// The managers and the twin.
    pub fn bus(&self) -> &HardwareBus {
        &self.bus
    }

    /// The controlling client, if a session is open.
    pub fn client(&self) -> Option<SocketAddr> {
        self.session.as_ref().map(|s| s.client)
    }

    /// Take what has arrived on the sockets: decode it and pass it through the link's faults.
    fn poll(&mut self) -> std::io::Result<()> {
        let now = self.bus.time();
        let mut buffer = [0u8; MAX_PACKET + 64];
        for (endpoint, socket) in Endpoint::ALL.into_iter().zip(&self.sockets) {
            loop {
                match socket.recv_from(&mut buffer) {
                    Ok((n, from)) => match decode(&buffer[..n]) {
                        Ok(p) => {
                            self.incoming
                                .send(&self.link, &mut self.rng, now, (endpoint, from, p))
                        }
                        Err(_) => self.stats.corrupt += 1,
                    },
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                    Err(e) => return Err(e),
                }
            }
        }
        while let Some((endpoint, from, p)) = self.incoming.receive(now) {
            self.take(endpoint, from, &p, now);
        }
        Ok(())
    }

    /// One packet that reached `endpoint` from `from` at time `now`.
    fn take(&mut self, endpoint: Endpoint, from: SocketAddr, p: &Packet, now: f64) {
        let kind = p.body.kind();
        if !kind.from_client() || kind.endpoint().is_some_and(|e| e != endpoint) {
            self.stats.misrouted += 1;
            return;
        }
        let live = self
            .session
            .as_ref()
            .filter(|s| now - s.last_heard <= SESSION_TIMEOUT);
        match live {
            Some(s) if s.client != from => {
                self.stats.foreign += 1;
                if self.log && !self.refused.contains(&from) && self.refused.len() < 64 {
                    eprintln!(
                        "mammoth serve: refusing {from}: {} is in control (one client at a time)",
                        s.client
                    );
                    self.refused.push(from);
                }
                return;
            }
            Some(_) => {}
            None => self.open_session(from),
        }
        let session = self.session.as_mut().expect("opened above");
        let epoch = session.inbox.epoch();
        if !session.inbox.admit(p, endpoint, &mut self.stats) {
            return;
        }
        session.last_heard = now;
        if epoch.is_some_and(|e| e != p.epoch) {
            // The client restarted: a new session with it, and new numbers from us.
            self.sessions += 1;
            self.outbox.restart(new_epoch());
        }
        self.bus.deliver(&p.body);
    }

    fn open_session(&mut self, client: SocketAddr) {
        if self.log {
            eprintln!("mammoth serve: serving {client}");
        }
        self.session = Some(Session {
            client,
            inbox: Inbox::default(),
            last_heard: self.bus.time(),
        });
        self.sessions += 1;
        self.outbox.restart(new_epoch());
        self.refused.clear();
    }

    /// Send what is due to the client.
    fn flush(&mut self) -> std::io::Result<()> {
        let now = self.bus.time();
        while let Some(p) = self.outgoing.receive(now) {
            let Some(client) = self.client() else {
                continue;
            };
            let endpoint = p.body.kind().endpoint().unwrap_or(Endpoint::Sensors);
            match self.sockets[endpoint as usize].send_to(&encode(&p), client) {
                Ok(_) => {}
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
    /// set, or (with `idle_exit`) no command has come for that long (s) after the first. When
    /// `stop` ends the run, the managers hold the rover as their watchdog does.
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
            if stop.load(Ordering::Relaxed) {
                self.bus.hold();
                break;
            }
            if idle || until.is_some_and(|u| self.bus.time() >= u) {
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
                let tripped = self.bus.watchdog_tripped();
                self.bus.advance_to(to, &mut self.produced);
                if !tripped && self.bus.watchdog_tripped() {
                    self.watchdog_trips += 1;
                }
                // Numbered as they go on the wire, and only to a client: the network's losses
                // then show as gaps.
                if self.session.is_some() {
                    for r in self.produced.drain(..) {
                        let port = r.body.kind().endpoint().unwrap_or(Endpoint::Sensors);
                        let p = self.outbox.packet(port, r.stamp, r.body);
                        self.stats.sent += 1;
                        self.outgoing.send(&self.link, &mut self.rng, p.stamp, p);
                    }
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
            sessions: self.sessions,
            watchdog_trips: self.watchdog_trips,
        })
    }
}
