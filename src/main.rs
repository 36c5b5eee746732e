//! The `genmat` command: a thin shell over the library (DESIGN.md §5).

mod cli;

fn main() {
    std::process::exit(cli::run());
}
