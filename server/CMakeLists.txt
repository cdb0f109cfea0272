# dpnav-server (owned by the server work; see issue 3).
