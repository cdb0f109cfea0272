# dpnav: the command-line tool (owner: CLI work). Placeholder until it lands.
