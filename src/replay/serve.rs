//! `tumbleweed view --serve`: the page over HTTP on localhost, for runs on a remote machine
//! (reach it through an SSH tunnel). One page, GET only, one connection at a time: the page
//! is self-contained, so the browser asks for nothing else.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};

/// Binds `127.0.0.1:port` (0: a free port the system picks).
pub fn bind(port: u16) -> std::io::Result<TcpListener> {
    TcpListener::bind(("127.0.0.1", port))
}

/// The address to open in a browser.
pub fn address(listener: &TcpListener) -> std::io::Result<String> {
    let addr: SocketAddr = listener.local_addr()?;
    Ok(format!("http://{addr}/replay.html"))
}

/// Answers requests until the process is stopped: `/` and `/replay.html` get the page,
/// anything else 404.
pub fn serve(listener: &TcpListener, html: &str) -> std::io::Result<()> {
    // A client that hangs up mid-request is its problem, not the server's.
    for stream in listener.incoming().flatten() {
        let _ = answer(stream, html);
    }
    Ok(())
}

fn answer(mut stream: TcpStream, html: &str) -> std::io::Result<()> {
    stream.set_read_timeout(Some(std::time::Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request = String::new();
    reader.by_ref().take(8192).read_line(&mut request)?;
    // Skip the headers (bounded), up to the blank line.
    let mut line = String::new();
    for _ in 0..100 {
        line.clear();
        if reader.by_ref().take(8192).read_line(&mut line)? == 0 || line.trim().is_empty() {
            break;
        }
    }
    let mut parts = request.split_whitespace();
    let (method, path) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let path = path.split(['?', '#']).next().unwrap_or("");
    let (status, kind, body) = match (method, path) {
        ("GET" | "HEAD", "/" | "/replay.html") => ("200 OK", "text/html; charset=utf-8", html),
        ("GET" | "HEAD", _) => ("404 Not Found", "text/plain", "not found\n"),
        _ => ("405 Method Not Allowed", "text/plain", "GET only\n"),
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if method != "HEAD" {
        stream.write_all(body.as_bytes())?;
    }
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn get(addr: SocketAddr, path: &str) -> String {
        let mut s = TcpStream::connect(addr).unwrap();
        write!(s, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    }

    #[test]
    fn serves_the_page_and_nothing_else() {
        let listener = bind(0).unwrap();
        let addr = listener.local_addr().unwrap();
        assert!(address(&listener).unwrap().starts_with("http://127.0.0.1:"));
        std::thread::spawn(move || serve(&listener, "<html>page</html>"));
        let page = get(addr, "/replay.html#t=3");
        assert!(page.starts_with("HTTP/1.1 200 OK"), "{page}");
        assert!(page.ends_with("<html>page</html>"));
        assert!(get(addr, "/").contains("page"));
        assert!(get(addr, "/etc/passwd").starts_with("HTTP/1.1 404"));
    }
}
