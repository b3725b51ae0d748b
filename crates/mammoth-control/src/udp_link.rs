//! The controller's side of the UDP protocol (docs/protocol.md): one local socket talking to the
//! three endpoints of the hardware (rotary manager, linear manager, sensor stream), which listen
//! on three consecutive ports.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use crate::assembler::FrameAssembler;
use crate::link_stats::LinkStats;
use crate::messages::{ActuatorCommands, SensorFrame};
use crate::protocol::{Body, MAX_PACKET, Packet, encode};
use crate::transport::{Transport, TransportError};

/// Re-subscribe this often (s), so that a lost subscription or a restarted server heals.
pub const SUBSCRIBE_PERIOD: f64 = 1.0;

/// The three endpoints of a hardware server whose rotary manager listens on `base`.
pub fn endpoints(base: SocketAddr) -> [SocketAddr; 3] {
    let at = |k: u16| SocketAddr::new(base.ip(), base.port().wrapping_add(k));
    [at(0), at(1), at(2)]
}

/// A [`Transport`] over UDP.
pub struct UdpLink {
    socket: UdpSocket,
    rotary: SocketAddr,
    linear: SocketAddr,
    sensors: SocketAddr,
    assembler: FrameAssembler,
    rotary_sequence: u32,
    linear_sequence: u32,
    subscribe_sequence: u32,
    last_subscribe: f64,
}

impl UdpLink {
    /// A link to the server whose rotary manager is at `server` (linear manager at the next
    /// port, sensor stream at the one after).
    pub fn connect(server: SocketAddr) -> Result<Self, TransportError> {
        let local: SocketAddr = if server.is_ipv4() {
            "0.0.0.0:0".parse().expect("a socket address")
        } else {
            "[::]:0".parse().expect("a socket address")
        };
        let socket = UdpSocket::bind(local)?;
        socket.set_nonblocking(true)?;
        let [rotary, linear, sensors] = endpoints(server);
        Ok(Self {
            socket,
            rotary,
            linear,
            sensors,
            assembler: FrameAssembler::default(),
            rotary_sequence: 0,
            linear_sequence: 0,
            subscribe_sequence: 0,
            last_subscribe: f64::NEG_INFINITY,
        })
    }

    /// The local address the link sends from.
    pub fn local_addr(&self) -> Result<SocketAddr, TransportError> {
        Ok(self.socket.local_addr()?)
    }

    fn send_packet(&mut self, to: SocketAddr, packet: &Packet) -> Result<(), TransportError> {
        match self.socket.send_to(&encode(packet), to) {
            Ok(_) => {
                self.assembler.count_sent(1);
                Ok(())
            }
            // A full buffer or an unreachable port is a lost packet, as on a real network.
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::ConnectionRefused
                ) =>
            {
                Ok(())
            }
            Err(e) => Err(e.into()),
        }
    }

    fn subscribe(&mut self, now: f64) -> Result<(), TransportError> {
        self.last_subscribe = now;
        for to in [self.rotary, self.linear, self.sensors] {
            self.subscribe_sequence = self.subscribe_sequence.wrapping_add(1);
            let p = Packet {
                sequence: self.subscribe_sequence,
                stamp: now,
                body: Body::Subscribe,
            };
            self.send_packet(to, &p)?;
        }
        Ok(())
    }
}

impl Transport for UdpLink {
    fn receive(&mut self, now: f64) -> Result<SensorFrame, TransportError> {
        if now - self.last_subscribe >= SUBSCRIBE_PERIOD || now < self.last_subscribe {
            self.subscribe(now)?;
        }
        let mut buffer = [0u8; MAX_PACKET + 64];
        loop {
            match self.socket.recv_from(&mut buffer) {
                Ok((n, from)) => {
                    if from != self.rotary && from != self.linear && from != self.sensors {
                        self.assembler.count_refused();
                        continue;
                    }
                    // Malformed packets are counted by the assembler and otherwise ignored.
                    let _ = self.assembler.take_bytes(&buffer[..n]);
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                // An ICMP "port unreachable" from an earlier send: the server is not up yet.
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(e.into()),
            }
        }
        Ok(*self.assembler.frame())
    }

    fn send(&mut self, now: f64, commands: &ActuatorCommands) -> Result<(), TransportError> {
        if !commands.is_finite() {
            return Err(TransportError::Closed(
                "refusing to send a command that is not finite".into(),
            ));
        }
        self.rotary_sequence = self.rotary_sequence.wrapping_add(1);
        let rotary = Packet {
            sequence: self.rotary_sequence,
            stamp: now,
            body: Body::RotaryWrite(commands.rotary),
        };
        self.send_packet(self.rotary, &rotary)?;
        self.linear_sequence = self.linear_sequence.wrapping_add(1);
        let linear = Packet {
            sequence: self.linear_sequence,
            stamp: now,
            body: Body::LinearCommand(commands.linear),
        };
        self.send_packet(self.linear, &linear)
    }

    fn stats(&self) -> LinkStats {
        self.assembler.stats()
    }
}
