use clap::Parser;

fn main() {
    let cli = weld_app::cli::Cli::parse();
    if let Err(e) = weld_app::run(cli) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
