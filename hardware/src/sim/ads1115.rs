//! A register-level ADS1115 with four single-ended inputs.
//!
//! Pointer byte, then 16-bit registers big-endian: conversion (0, read-only), config (1, power-up
//! 0x8583), thresholds (2, 3). Writing config with MODE = 1 (single-shot) and OS = 1 starts one
//! conversion on the MUX input; OS reads 0 while it runs and 1 when done, after one sample period
//! of simulated time. MODE = 0 converts continuously.

use super::device::RegisterDevice;

const OS: u16 = 0x8000;
const MODE: u16 = 0x0100;
const CONFIG_RESET: u16 = 0x8583;
const DATA_RATES_SPS: [f64; 8] = [8.0, 16.0, 32.0, 64.0, 128.0, 250.0, 475.0, 860.0];
const FULL_SCALES_V: [f64; 8] = [6.144, 4.096, 2.048, 1.024, 0.512, 0.256, 0.256, 0.256];

/// One ADS1115.
#[derive(Clone, Debug)]
pub struct Ads1115Model {
    regs: [u16; 4],
    pointer: u8,
    pending_msb: Option<u8>,
    read_index: usize,
    remaining_s: Option<f64>,
    inputs_v: [f64; 4],
}

impl Ads1115Model {
    pub fn new() -> Self {
        Ads1115Model {
            regs: [0, CONFIG_RESET, 0x8000, 0x7FFF],
            pointer: 0,
            pending_msb: None,
            read_index: 0,
            remaining_s: None,
            inputs_v: [0.0; 4],
        }
    }

    pub fn config(&self) -> u16 {
        self.regs[1]
    }

    /// Sets the input voltages and runs the conversion timer.
    pub fn advance(&mut self, dt_s: f64, inputs_v: [f64; 4]) {
        self.inputs_v = inputs_v;
        if self.config() & MODE == 0 {
            self.regs[0] = self.convert();
            return;
        }
        if let Some(remaining) = self.remaining_s {
            if remaining > dt_s {
                self.remaining_s = Some(remaining - dt_s);
            } else {
                self.remaining_s = None;
                self.regs[0] = self.convert();
            }
        }
    }

    /// The code for the MUX input's voltage (single-ended inputs; differential ones read 0).
    fn convert(&self) -> u16 {
        let config = self.config();
        let mux = usize::from((config >> 12) & 0x07);
        let full_scale_v = FULL_SCALES_V[usize::from((config >> 9) & 0x07)];
        let volts = if mux >= 4 {
            self.inputs_v[mux - 4]
        } else {
            0.0
        };
        let code = (volts / full_scale_v * 32768.0)
            .round()
            .clamp(-32768.0, 32767.0) as i16;
        code as u16
    }

    fn sample_period_s(&self) -> f64 {
        1.0 / DATA_RATES_SPS[usize::from((self.config() >> 5) & 0x07)]
    }

    fn write_register(&mut self, value: u16) {
        match self.pointer {
            1 => {
                let start = (value & (OS | MODE)) == (OS | MODE) && self.remaining_s.is_none();
                self.regs[1] = value & !OS;
                if start {
                    self.remaining_s = Some(self.sample_period_s());
                }
            }
            2 | 3 => self.regs[usize::from(self.pointer)] = value,
            _ => {} // the conversion register is read-only
        }
    }

    fn read_register(&self) -> u16 {
        match self.pointer {
            1 if self.remaining_s.is_none() => self.regs[1] | OS,
            p => self.regs[usize::from(p)],
        }
    }
}

impl Default for Ads1115Model {
    fn default() -> Self {
        Self::new()
    }
}

impl RegisterDevice for Ads1115Model {
    fn set_pointer(&mut self, pointer: u8) {
        self.pointer = pointer & 0x03;
        self.pending_msb = None;
        self.read_index = 0;
    }

    fn write_data(&mut self, byte: u8) {
        match self.pending_msb.take() {
            None => self.pending_msb = Some(byte),
            Some(msb) => self.write_register(u16::from_be_bytes([msb, byte])),
        }
    }

    fn read_data(&mut self) -> u8 {
        let bytes = self.read_register().to_be_bytes();
        let byte = bytes[self.read_index % 2];
        self.read_index += 1;
        byte
    }

    fn stop(&mut self) {
        self.pending_msb = None;
        self.read_index = 0;
    }
}
