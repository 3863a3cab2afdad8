//! The exoloop command-line tool.

fn main() {
    println!("exoloop");
}
