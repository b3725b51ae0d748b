//! The controller's side of the UDP protocol (docs/protocol.md): one local socket talking to the
//! four endpoints of the hardware (rotary manager, linear manager, sensor stream, depth stream),
//! which listen on four consecutive ports.
//!
//! The link draws a fresh epoch when it connects, so a restarted client is served at once even
//! from the same address; it follows the hardware's epoch likewise, so a restarted server is heard
//! at once, and stray packets of the server's previous run are dropped as stale.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use crate::assembler::FrameAssembler;
use crate::link_stats::LinkStats;
use crate::messages::{ActuatorCommands, SensorFrame};
use crate::protocol::{Body, Endpoint, MAX_PACKET, Outbox, Packet, encode, new_epoch};
use crate::transport::{Transport, TransportError};

/// Re-subscribe this often (s), so that a lost subscription or a restarted server heals.
pub const SUBSCRIBE_PERIOD: f64 = 1.0;

/// The four endpoints of a hardware server whose rotary manager listens on `base`.
pub fn endpoints(base: SocketAddr) -> [SocketAddr; Endpoint::ALL.len()] {
    Endpoint::ALL.map(|e| SocketAddr::new(base.ip(), base.port().wrapping_add(e as u16)))
}

/// A [`Transport`] over UDP.
pub struct UdpLink {
    socket: UdpSocket,
    endpoints: [SocketAddr; Endpoint::ALL.len()],
    assembler: FrameAssembler,
    outbox: Outbox,
    last_subscribe: f64,
}

impl UdpLink {
    /// A link to the server whose rotary manager is at `server` (the linear manager, the sensor
    /// stream and the depth stream on the next three ports), from a free local port.
    pub fn connect(server: SocketAddr) -> Result<Self, TransportError> {
        let local: SocketAddr = if server.is_ipv4() {
            "0.0.0.0:0".parse().expect("a socket address")
        } else {
            "[::]:0".parse().expect("a socket address")
        };
        Self::connect_from(server, local)
    }

    /// A link to `server` from the local address `local` (a fixed port, as a rover's computer
    /// would use), in a new epoch.
    pub fn connect_from(server: SocketAddr, local: SocketAddr) -> Result<Self, TransportError> {
        let socket = UdpSocket::bind(local)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            endpoints: endpoints(server),
            assembler: FrameAssembler::default(),
            outbox: Outbox::new(new_epoch()),
            last_subscribe: f64::NEG_INFINITY,
        })
    }

    /// The local address the link sends from.
    pub fn local_addr(&self) -> Result<SocketAddr, TransportError> {
        Ok(self.socket.local_addr()?)
    }

    /// This client's epoch.
    pub fn epoch(&self) -> u32 {
        self.outbox.epoch()
    }

    /// The hardware's epoch, once it has been heard (it changes when the hardware restarts).
    pub fn hardware_epoch(&self) -> Option<u32> {
        self.assembler.epoch()
    }

    fn send_packet(&mut self, to: Endpoint, packet: &Packet) -> Result<(), TransportError> {
        match self
            .socket
            .send_to(&encode(packet), self.endpoints[to as usize])
        {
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
        // One sequence per port (the four endpoints are four receivers), so the order in which
        // the four go out, or arrive, does not matter.
        for to in Endpoint::ALL {
            let p = self.outbox.packet(to, now, Body::Subscribe);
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
                    // Malformed datagrams are counted as corrupt whoever sent them (the
                    // protocol's order of precedence), then strangers' as foreign.
                    match Endpoint::ALL
                        .into_iter()
                        .find(|e| self.endpoints[*e as usize] == from)
                    {
                        Some(endpoint) => {
                            let _ = self.assembler.take_bytes(&buffer[..n], endpoint);
                        }
                        None => self.assembler.count_stranger(&buffer[..n]),
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                // An ICMP "port unreachable" from an earlier send: the server is not up yet.
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(e.into()),
            }
        }
        Ok(self.assembler.frame().clone())
    }

    fn send(&mut self, now: f64, commands: &ActuatorCommands) -> Result<(), TransportError> {
        if !commands.is_finite() {
            return Err(TransportError::Closed(
                "refusing to send a command that is not finite".into(),
            ));
        }
        let rotary = self
            .outbox
            .packet(Endpoint::Rotary, now, Body::RotaryWrite(commands.rotary));
        self.send_packet(Endpoint::Rotary, &rotary)?;
        let linear =
            self.outbox
                .packet(Endpoint::Linear, now, Body::LinearCommand(commands.linear));
        self.send_packet(Endpoint::Linear, &linear)
    }

    fn stats(&self) -> LinkStats {
        self.assembler.stats()
    }
}
