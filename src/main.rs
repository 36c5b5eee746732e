//! The `genmat` command: a thin shell over the library (docs/design.md §5).

mod cli;

fn main() {
    std::process::exit(cli::run());
}
