fn main() { println!("stoch-operator: not yet implemented (see issue 5)"); }
