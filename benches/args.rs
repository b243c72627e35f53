//! Command-line arguments of the Rust benches (included by `#[path]`, not a bench itself).

/// The value after `--name`, parsed.
pub fn flag<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::args().skip_while(|a| a != name).nth(1).and_then(|v| v.parse().ok())
}

/// The grid size: the first number that is not the value of a `--flag`.
pub fn grid_size(default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    (1..args.len()).filter(|&i| !args[i - 1].starts_with("--")).find_map(|i| args[i].parse().ok()).unwrap_or(default)
}
