# The dpnav CLI (batch planning on files needs only core/) and, with the
# server build, dpnav::client and dpnav-loadtest.
add_subdirectory(cli)
