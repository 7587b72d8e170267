//! A register-level PCA9685.
//!
//! Modelled as the datasheet says: power-up MODE1 = 0x11 (asleep, all-call), MODE2 = 0x04,
//! PRESCALE = 0x1E and every channel full-off; PRESCALE writes are ignored unless SLEEP is set;
//! values below 3 read back as 3; auto-increment (AI) walks the registers and rolls over from
//! LED15_OFF_H (0x45) to MODE1; ALL_LED writes land in every channel and read back as zero;
//! full-off wins over full-on. Simplification: outputs run whenever the oscillator is awake
//! (RESTART is kept as a flag: set on entering sleep, cleared by writing 1).

use super::device::RegisterDevice;

pub const MODE1: u8 = 0x00;
pub const MODE2: u8 = 0x01;
pub const LED0_ON_L: u8 = 0x06;
pub const LED15_OFF_H: u8 = 0x45;
pub const ALL_LED_ON_L: u8 = 0xFA;
pub const ALL_LED_OFF_H: u8 = 0xFD;
pub const PRESCALE: u8 = 0xFE;
pub const MODE1_RESTART: u8 = 0x80;
pub const MODE1_EXTCLK: u8 = 0x40;
pub const MODE1_AI: u8 = 0x20;
pub const MODE1_SLEEP: u8 = 0x10;
pub const MODE1_ALLCALL: u8 = 0x01;
/// Bit 4 of LEDn_ON_H / LEDn_OFF_H.
pub const FULL_BIT: u8 = 0x10;
/// The LED all-call address (answers while MODE1 ALLCALL is set).
pub const ALL_CALL_ADDRESS: u8 = 0x70;
const CHANNELS: usize = 16;

/// The chip's registers and its true oscillator.
#[derive(Clone, Debug)]
pub struct Pca9685Model {
    regs: [u8; 256],
    pointer: u8,
    oscillator_hz: f64,
}

impl Pca9685Model {
    /// A chip just powered up, with its own (true) oscillator frequency.
    pub fn new(oscillator_hz: f64) -> Self {
        let mut regs = [0u8; 256];
        regs[usize::from(MODE1)] = MODE1_SLEEP | MODE1_ALLCALL;
        regs[usize::from(MODE2)] = 0x04;
        regs[usize::from(PRESCALE)] = 0x1E;
        for channel in 0..CHANNELS {
            regs[Self::led_base(channel) + 3] = FULL_BIT;
        }
        Pca9685Model {
            regs,
            pointer: 0,
            oscillator_hz,
        }
    }

    fn led_base(channel: usize) -> usize {
        usize::from(LED0_ON_L) + 4 * channel
    }

    pub fn register(&self, address: u8) -> u8 {
        self.regs[usize::from(address)]
    }

    pub fn mode1(&self) -> u8 {
        self.register(MODE1)
    }

    pub fn prescale(&self) -> u8 {
        self.register(PRESCALE)
    }

    pub fn is_asleep(&self) -> bool {
        self.mode1() & MODE1_SLEEP != 0
    }

    pub fn answers_all_call(&self) -> bool {
        self.mode1() & MODE1_ALLCALL != 0
    }

    /// The PWM frequency the chip really produces.
    pub fn pwm_hz(&self) -> f64 {
        self.oscillator_hz / (4096.0 * (f64::from(self.prescale()) + 1.0))
    }

    /// `(on, off, full_on, full_off)` of `channel`.
    pub fn channel(&self, channel: usize) -> (u16, u16, bool, bool) {
        let base = Self::led_base(channel);
        let word = |i: usize| u16::from(self.regs[i]) | (u16::from(self.regs[i + 1] & 0x0F) << 8);
        (
            word(base),
            word(base + 2),
            self.regs[base + 1] & FULL_BIT != 0,
            self.regs[base + 3] & FULL_BIT != 0,
        )
    }

    /// The pulse width on `channel` in µs, or `None` when it sends no servo pulse (asleep,
    /// full-off, full-on, or ON = OFF).
    pub fn pulse_us(&self, channel: usize) -> Option<f64> {
        if self.is_asleep() || channel >= CHANNELS {
            return None;
        }
        let (on, off, full_on, full_off) = self.channel(channel);
        if full_off || full_on || on == off {
            return None;
        }
        let width_counts = (i32::from(off) - i32::from(on)).rem_euclid(4096);
        Some(f64::from(width_counts) / 4096.0 * 1e6 / self.pwm_hz())
    }

    fn write_register(&mut self, register: u8, value: u8) {
        match register {
            MODE1 => self.write_mode1(value),
            PRESCALE => {
                if self.is_asleep() {
                    self.regs[usize::from(PRESCALE)] = value.max(3);
                } else {
                    tracing::debug!(value, "PCA9685 PRESCALE write ignored: the chip is awake");
                }
            }
            ALL_LED_ON_L..=ALL_LED_OFF_H => {
                let offset = usize::from(register - ALL_LED_ON_L);
                for channel in 0..CHANNELS {
                    self.regs[Self::led_base(channel) + offset] = value;
                }
            }
            0x01..=LED15_OFF_H => self.regs[usize::from(register)] = value,
            _ => {} // reserved and test-mode registers
        }
    }

    fn write_mode1(&mut self, value: u8) {
        let old = self.mode1();
        let entering_sleep = old & MODE1_SLEEP == 0 && value & MODE1_SLEEP != 0;
        let mut restart = old & MODE1_RESTART;
        if value & MODE1_RESTART != 0 || entering_sleep {
            // Writing 1 clears RESTART; going to sleep with the outputs running sets it.
            restart = if entering_sleep { MODE1_RESTART } else { 0 };
        }
        let extclk = (old | value) & MODE1_EXTCLK; // sticky until reset
        self.regs[usize::from(MODE1)] =
            (value & !(MODE1_RESTART | MODE1_EXTCLK)) | extclk | restart;
    }

    fn advance_pointer(&mut self) {
        if self.mode1() & MODE1_AI == 0 {
            return;
        }
        self.pointer = if self.pointer == LED15_OFF_H {
            MODE1
        } else {
            self.pointer.wrapping_add(1)
        };
    }
}

impl RegisterDevice for Pca9685Model {
    fn set_pointer(&mut self, pointer: u8) {
        self.pointer = pointer;
    }

    fn write_data(&mut self, byte: u8) {
        self.write_register(self.pointer, byte);
        self.advance_pointer();
    }

    fn read_data(&mut self) -> u8 {
        let value = match self.pointer {
            ALL_LED_ON_L..=ALL_LED_OFF_H => 0,
            p => self.register(p),
        };
        self.advance_pointer();
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(chip: &mut Pca9685Model, bytes: &[u8]) {
        chip.set_pointer(bytes[0]);
        bytes[1..].iter().for_each(|b| chip.write_data(*b));
    }

    #[test]
    fn powers_up_asleep_with_outputs_off() {
        let chip = Pca9685Model::new(25e6);
        assert_eq!(chip.mode1(), 0x11);
        assert_eq!(chip.prescale(), 0x1E);
        assert_eq!(chip.pulse_us(0), None);
    }

    #[test]
    fn prescale_is_only_writable_asleep() {
        let mut chip = Pca9685Model::new(25e6);
        write(&mut chip, &[PRESCALE, 121]);
        assert_eq!(chip.prescale(), 121);
        write(&mut chip, &[MODE1, MODE1_AI]);
        write(&mut chip, &[PRESCALE, 100]);
        assert_eq!(chip.prescale(), 121, "ignored while awake");
        write(&mut chip, &[MODE1, MODE1_AI | MODE1_SLEEP]);
        assert_ne!(
            chip.mode1() & MODE1_RESTART,
            0,
            "sleeping while running sets RESTART"
        );
        write(&mut chip, &[PRESCALE, 1]);
        assert_eq!(chip.prescale(), 3, "hardware minimum");
    }

    #[test]
    fn without_auto_increment_bytes_land_in_one_register() {
        let mut chip = Pca9685Model::new(25e6);
        write(&mut chip, &[MODE1, 0x00]);
        write(&mut chip, &[LED0_ON_L + 2, 0x33, 0x01]);
        assert_eq!(chip.register(LED0_ON_L + 2), 0x01);
        assert_eq!(chip.register(LED0_ON_L + 3), FULL_BIT, "OFF_H untouched");
    }

    #[test]
    fn pulse_width_follows_the_true_oscillator() {
        let mut chip = Pca9685Model::new(26e6);
        write(&mut chip, &[PRESCALE, 121]);
        write(&mut chip, &[MODE1, MODE1_AI]);
        write(&mut chip, &[LED0_ON_L, 0, 0, 0x33, 0x01]);
        let pulse = chip.pulse_us(0).expect("channel 0 runs");
        // 307 counts of a 26 MHz / (4096 * 122) period.
        let expected = 307.0 / 4096.0 * 1e6 / (26e6 / (4096.0 * 122.0));
        assert!((pulse - expected).abs() < 1e-9, "{pulse}");
        write(&mut chip, &[ALL_LED_OFF_H - 1, 0x00, FULL_BIT]);
        assert_eq!(
            chip.pulse_us(0),
            None,
            "ALL_LED full-off reaches every channel"
        );
        assert_eq!(chip.read_data_at(ALL_LED_OFF_H), 0);
    }

    impl Pca9685Model {
        fn read_data_at(&mut self, register: u8) -> u8 {
            self.set_pointer(register);
            self.read_data()
        }
    }
}
