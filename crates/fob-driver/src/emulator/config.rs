//! What to emulate: the units of the flock, addressing, baud rate, revision, noise and seed.

use super::NoiseModel;
use crate::command::AddressingMode;
use crate::record::Options;

/// One FBB unit of the emulated flock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitConfig {
    /// FBB address (0 = standalone).
    pub address: u8,
    /// Has a sensor (an ERC has none).
    pub sensor: bool,
    /// Its transmitter is an Extended Range Transmitter (the unit is an ERC).
    pub ert: bool,
    /// Has a (standard or extended) transmitter.
    pub transmitter: bool,
}

/// What to emulate.
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorConfig {
    /// The same options type the driver uses (§16).
    pub options: Options,
    /// Units; the first is the one on the port (address 0 standalone, else the master).
    pub units: Vec<UnitConfig>,
    /// Addressing mode.
    pub mode: AddressingMode,
    /// Baud rate for byte pacing.
    pub baud: u32,
    /// Crystal MHz (EXAMINE 2).
    pub crystal_mhz: u8,
    /// PROM revision reported by EXAMINE 1.
    pub revision: (u8, u8),
    /// Noise seed.
    pub seed: u64,
    /// Noise model.
    pub noise: NoiseModel,
    /// Button byte the emulated buttons report (0x00, 0x10, 0x30, 0x70).
    pub button: u8,
}

impl EmulatorConfig {
    /// One standalone Bird (address 0) at 115200 baud.
    pub fn standalone() -> EmulatorConfig {
        EmulatorConfig {
            options: Options::default(),
            units: vec![UnitConfig {
                address: 0,
                sensor: true,
                ert: false,
                transmitter: true,
            }],
            mode: AddressingMode::Normal,
            baud: 115_200,
            crystal_mhz: 25,
            revision: (3, 83),
            seed: 1,
            noise: NoiseModel::none(),
            button: 0,
        }
    }

    /// `n` Birds with sensors at addresses 1..=n on one port, the transmitter on the
    /// master (address 1). Needs AUTO-CONFIG before it measures (MAN p.36).
    pub fn flock(n: u8) -> EmulatorConfig {
        EmulatorConfig {
            units: (1..=n.max(1))
                .map(|a| UnitConfig {
                    address: a,
                    sensor: true,
                    ert: false,
                    transmitter: a == 1,
                })
                .collect(),
            ..EmulatorConfig::standalone()
        }
    }

    /// An ERC (address 1, no sensor, ERT) and `n` sensor Birds at 2..=n+1.
    pub fn with_erc(n: u8) -> EmulatorConfig {
        let mut c = EmulatorConfig::flock(n + 1);
        c.units[0] = UnitConfig {
            address: 1,
            sensor: false,
            ert: true,
            transmitter: true,
        };
        c
    }
}
