//! Hostile command samples: random bytes under random encodings, truncated postcard, oversized
//! payloads, wrong schemas, and JSON with NaN, 1e309, out-of-range values, strings for numbers,
//! unknown gaits and modes. Every sample is checked with the protocol's own decoder, under the
//! encoding string the robot will see, to be one the robot must reject.

use stoch_protocol::{decode_command_at, Command, CommandKind, Format, Keys, Schema};

/// One sample to put.
#[derive(Clone, Debug)]
pub struct Hostile {
    pub key: String,
    pub encoding: Option<String>,
    pub payload: Vec<u8>,
}

impl Hostile {
    fn new(key: String, encoding: Option<&str>, payload: impl Into<Vec<u8>>) -> Hostile {
        Hostile {
            key,
            encoding: encoding.map(String::from),
            payload: payload.into(),
        }
    }

    /// The encoding string a subscriber sees (zenoh maps known MIME types to its own ids).
    fn seen_encoding(&self) -> String {
        match &self.encoding {
            Some(e) => zenoh::bytes::Encoding::from(e.as_str()).to_string(),
            None => zenoh::bytes::Encoding::default().to_string(),
        }
    }

    /// True if the robot's decoder rejects it.
    pub fn is_rejected(&self) -> bool {
        decode_command_at(&self.key, Some(&self.seen_encoding()), &self.payload).is_err()
    }
}

/// xorshift64*: deterministic for a seed, so a failure can be replayed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }

    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    pub fn bytes(&mut self, len: usize) -> Vec<u8> {
        (0..len).map(|_| self.next() as u8).collect()
    }
}

/// The payload cap is 64 KiB; this is well over it.
pub const OVERSIZED: usize = 100 * 1024;

/// Random bytes on a random command key under a random encoding.
pub fn random(keys: &Keys, rng: &mut Rng) -> Hostile {
    let kind = CommandKind::ALL[rng.below(CommandKind::ALL.len())];
    let garbage: String = (0..1 + rng.below(24))
        .map(|_| (b' ' + rng.below(95) as u8) as char)
        .collect();
    let encodings = [
        Some(Schema::Command(kind).postcard_encoding().to_string()),
        Some("application/json".into()),
        Some("text/plain".into()),
        None,
        Some(garbage),
    ];
    let encoding = encodings[rng.below(encodings.len())].clone();
    let len = rng.below(48);
    Hostile {
        key: keys.cmd(kind),
        encoding,
        payload: rng.bytes(len),
    }
}

/// A payload over the cap, on every key in turn.
pub fn oversized(keys: &Keys, rng: &mut Rng, n: usize) -> Hostile {
    let kind = CommandKind::ALL[n % CommandKind::ALL.len()];
    let encoding = if n.is_multiple_of(2) {
        Some("application/json")
    } else {
        None
    };
    Hostile::new(keys.cmd(kind), encoding, rng.bytes(OVERSIZED))
}

/// Valid commands cut short, in postcard.
fn truncated(keys: &Keys) -> Vec<Hostile> {
    let heartbeat = Command::Heartbeat(stoch_protocol::Heartbeat {
        operator: "intruder".into(),
        seq: 300,
    });
    let mut out = Vec::new();
    for command in [
        Command::Frequency(0.5),
        Command::Turn(0.9),
        Command::Height(0.17),
        heartbeat,
    ] {
        let bytes = command.encode(Format::Postcard).expect("encodes");
        for cut in [0, 1, bytes.len() / 2, bytes.len() - 1] {
            let encoding = command.encoding(Format::Postcard);
            out.push(Hostile::new(
                keys.cmd(command.kind()),
                Some(encoding),
                bytes[..cut].to_vec(),
            ));
        }
    }
    out
}

/// Bad values in JSON (and as bare words), and valid values under a wrong schema.
fn bad_values(keys: &Keys) -> Vec<Hostile> {
    let json = Some("application/json");
    let plain = Some("text/plain");
    let cmd = |k| keys.cmd(k);
    use CommandKind::*;
    let mut out = vec![
        Hostile::new(cmd(Frequency), json, "NaN"),
        Hostile::new(cmd(Frequency), plain, "nan"),
        Hostile::new(cmd(Amplitude), json, "1e309"),
        Hostile::new(cmd(Turn), None, "-1e309"),
        Hostile::new(cmd(Frequency), json, "-5"),
        Hostile::new(cmd(Height), json, "0.5"),
        Hostile::new(cmd(Frequency), json, "\"2.0\""),
        Hostile::new(cmd(Amplitude), json, "\"0.5\""),
        Hostile::new(cmd(Gait), json, "\"jog\""),
        Hostile::new(cmd(Gait), plain, "moonwalk"),
        Hostile::new(cmd(Gait), json, "3"),
        Hostile::new(cmd(Mode), json, "\"fly\""),
        Hostile::new(cmd(Mode), json, "{\"mode\": \"walk\"}"),
        Hostile::new(
            cmd(Heartbeat),
            json,
            "{\"operator\": \"Bad Id\", \"seq\": 1}",
        ),
        Hostile::new(cmd(Heartbeat), json, "{\"operator\": \"x\", \"seq\": -1}"),
        Hostile::new(
            cmd(Frequency),
            Some("application/x-postcard;stoch/v1/cmd/frequency"),
            "2.0",
        ),
    ];
    let half = Command::Frequency(0.5)
        .encode(Format::Postcard)
        .expect("encodes");
    for schema in [
        "application/x-postcard;stoch/v2/cmd/frequency",
        "application/x-postcard;stoch/v1/cmd/turn",
    ] {
        out.push(Hostile::new(cmd(Frequency), Some(schema), half.clone()));
    }
    out.push(Hostile::new(
        cmd(Frequency),
        Some("application/json;stoch/v1/cmd/turn"),
        "0.5",
    ));
    out
}

/// The hand-made hostile samples (each must be rejected: the caller checks).
pub fn crafted(keys: &Keys) -> Vec<Hostile> {
    let mut out = truncated(keys);
    out.extend(bad_values(keys));
    out
}
