//! Prints the golden postcard bytes of one fixed message of each type, as Rust constants to paste
//! into `tests/protocol/golden.rs` after a deliberate protocol version bump (never to make a
//! failing golden test pass: a changed golden means the wire format changed).

#[path = "../tests/protocol/golden_samples.rs"]
mod golden_samples;

use golden_samples::*;
use stoch_protocol::{Format, WireMessage};

fn main() {
    let all: Vec<(&str, Vec<u8>)> = vec![
        (
            "joints",
            joints()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "cpg",
            cpg()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "imu",
            imu()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "body",
            body()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "odometry",
            odometry()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "limits",
            limits()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "loop",
            loop_health()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "status",
            status()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "event",
            event()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
        (
            "info",
            info()
                .encode(Format::Postcard)
                .expect("a fixed message encodes"),
        ),
    ];
    for (name, bytes) in all {
        println!("const {}: [u8; {}] = [", name.to_uppercase(), bytes.len());
        for chunk in bytes.chunks(16) {
            let line: Vec<String> = chunk.iter().map(|b| format!("0x{b:02x}")).collect();
            println!("    {},", line.join(", "));
        }
        println!("];");
    }
}
