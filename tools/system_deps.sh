#!/usr/bin/env bash
# The Debian packages the tests use beyond PyPI: Xvfb (the PyBullet GUI test runs under a virtual X
# display). Installed with apt-get when missing, if this runs as root on a Debian/Ubuntu machine
# (a CI runner); otherwise one line says what to install, and that test skips. Never fails the build.
set -u
missing=()
command -v Xvfb >/dev/null 2>&1 || missing+=(xvfb)
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "system_deps: installing ${missing[*]} (apt-get)" >&2
    if ! { DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null 2>&1 \
           || { apt-get update -qq >/dev/null 2>&1 \
                && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null 2>&1; }; }; then
        echo "system_deps: apt-get could not install ${missing[*]}: the GUI test will skip" >&2
    fi
else
    echo "system_deps: ${missing[*]} not installed (Debian/Ubuntu: sudo apt-get install ${missing[*]}): the GUI test will skip" >&2
fi
exit 0
