"""ROS_DOMAIN_ID reservation, so that parallel runs on one machine never share a DDS domain.

A run (or a test graph) holds an exclusive `flock` on `<tmp>/satsim-domains/<id>.lock` for its
lifetime. The lock is the kernel's: it disappears with the last process holding the descriptor
(the launcher passes it to its nodes, so orphaned nodes keep their domain), so a crashed run never
leaks a domain. Picking a random start and probing upwards spreads concurrent runs over 1..100
(Fast DDS' port arithmetic allows 0..232; 100 keeps the ports in the usual range).

A user-chosen id (an exported ROS_DOMAIN_ID) is locked the same way (`domain_for_run`): a second
graph on an id another run holds is refused with one line naming the holder. The one exception
is an id held by the run's own process or one of its ancestors of the same user (a test harness
or a campaign that reserved the id and exported it for the run it starts).

DDS domains are machine-wide, so the locks are shared by every Unix user: the directory is
sticky and world-writable like /tmp (mode 1777); each lock file is created by the first run that
needs it, with mode 0644, and kept. Another user opens it read-only: `flock` works on a read-only
descriptor, so a domain held by one user's run is seen as held by everybody else's.
"""
import errno
import fcntl
import os
import pwd
import stat
import tempfile
import zlib
import time

FIRST_ID = 1
LAST_ID = 100
MAX_ID = 232          # Fast DDS: ports 7400 + 250 id + ... must stay below 65536


class DomainError(RuntimeError):
    """No domain for the run (bad ROS_DOMAIN_ID, id held by another run, lock directory
    unusable); str() is one line."""


def lock_dir():
    """The directory of the domain lock files (<tmp>/satsim-domains, created world-writable and
    sticky, 1777), shared by every user's runs.

    Returns
    -------
    str
        The directory (DomainError when it is not a directory).
    """
    d = os.path.join(tempfile.gettempdir(), "satsim-domains")
    try:
        os.mkdir(d, 0o1777)
    except FileExistsError:
        pass
    st = os.lstat(d)
    if not stat.S_ISDIR(st.st_mode):
        raise DomainError(f"domain lock directory {d} is not a directory")
    # mkdir's mode is cut by the umask (1755): other users could not create their lock files
    if stat.S_IMODE(st.st_mode) != 0o1777 and st.st_uid == os.geteuid():
        os.chmod(d, 0o1777)
    return d


def lock_path(domain_id):
    """The lock file of a domain id.

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID.

    Returns
    -------
    str
        <lock_dir>/<id>.lock.
    """
    return os.path.join(lock_dir(), f"{int(domain_id)}.lock")


class DomainReservation:
    """An exclusive claim on one ROS domain id; `release()` (or process exit) frees it.

    Parameters
    ----------
    domain_id : int
        The id held.
    fd : int
        The descriptor holding the flock of its lock file.
    """

    def __init__(self, domain_id, fd):
        self.domain_id = domain_id
        self._fd = fd

    def fileno(self):
        """The locked descriptor: a child process that inherits it holds the lock with it.

        Returns
        -------
        int or None
            The descriptor (None after `release`).
        """
        return self._fd

    def release(self):
        """Free the domain id (close the locked descriptor); a second call does nothing."""
        if self._fd is not None:
            os.close(self._fd)          # closing the descriptor drops the flock
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()

    def __del__(self):
        self.release()


def _user(uid):
    try:
        return pwd.getpwuid(uid).pw_name
    except KeyError:
        return str(uid)


def _open_lock_file(path):
    """A descriptor on the lock file, created (mode 0644) if missing; read-only if another user
    owns it. Never O_CREAT on an existing file (fs.protected_regular refuses that in a sticky
    directory for files of other users)."""
    for _ in range(5):
        try:
            return os.open(path, os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC)
        except PermissionError:
            try:   # another user's lock file: a read-only descriptor can hold the flock too
                return os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
            except PermissionError:
                st = os.stat(path)
                raise DomainError(f"cannot open the domain lock file {path} (owner "
                                  f"{_user(st.st_uid)}, mode {stat.S_IMODE(st.st_mode):04o})") from None
        except FileNotFoundError:
            pass
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except FileExistsError:
            continue       # another run created it meanwhile: open that one
        except PermissionError:
            d = os.path.dirname(path)
            st = os.stat(d)
            raise DomainError(f"cannot create the domain lock file {path}: the directory is mode "
                              f"{stat.S_IMODE(st.st_mode):04o}, owner {_user(st.st_uid)} (it must be "
                              f"1777: run 'chmod 1777 {d}' as its owner)") from None
        os.fchmod(fd, 0o644)   # readable by every user whatever the umask
        return fd
    raise DomainError(f"cannot open the domain lock file {path}")


def try_reserve(domain_id):
    """The reservation of `domain_id`, or None if another process holds it.

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID.

    Returns
    -------
    DomainReservation or None
        The claim.
    """
    fd = _open_lock_file(lock_path(domain_id))
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        os.close(fd)
        if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return None
        raise
    return DomainReservation(int(domain_id), fd)


def holder(domain_id):
    """(pid, user name) of the process holding the lock of `domain_id` (from /proc/locks), or
    None if nobody holds it (or it cannot be told).

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID.

    Returns
    -------
    tuple of (int, str) or None
        The holder.
    """
    h = _holder(domain_id)
    return None if h is None else (h[0], "unknown" if h[1] is None else _user(h[1]))


def _holder(domain_id):
    """(pid, uid or None) of the holder of `domain_id`'s lock, or None."""
    try:
        st = os.stat(lock_path(domain_id))
        with open("/proc/locks", encoding="ascii", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return None
    for ln in lines:
        fields = ln.split()
        if len(fields) < 6 or fields[1] == "->" or fields[1] != "FLOCK":
            continue
        try:
            major, minor, ino = fields[5].split(":")
            if (int(major, 16), int(minor, 16), int(ino)) != (os.major(st.st_dev), os.minor(st.st_dev), st.st_ino):
                continue
            pid = int(fields[4])
        except ValueError:
            continue
        try:
            uid = os.stat(f"/proc/{pid}").st_uid
        except OSError:
            uid = None
        return pid, uid
    return None


def _self_and_ancestors():
    pids, pid = [], os.getpid()
    while pid > 1 and pid not in pids:
        pids.append(pid)
        try:
            with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
                pid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
    return pids


def requested_domain_id(environ=None):
    """The ROS_DOMAIN_ID the caller exported (None if unset or empty); DomainError if it is not
    an integer in 0..MAX_ID.

    Parameters
    ----------
    environ : Mapping[str, str], optional
        Environment (default: os.environ).

    Returns
    -------
    int or None
        The id.
    """
    raw = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
    if not raw:
        return None
    try:
        did = int(raw, 10)
    except ValueError:
        did = None
    if did is None or not 0 <= did <= MAX_ID:
        raise DomainError(f"ROS_DOMAIN_ID {raw!r} is not an integer in 0..{MAX_ID}")
    return did


def domain_for_run(environ=None):
    """(domain id, reservation or None) for a new graph: the caller's ROS_DOMAIN_ID, locked for
    the run's lifetime like the automatic ones, else a reserved free id. DomainError (one line)
    if the exported id is malformed or held by another run. The reservation is None when the id
    is held by this process or an ancestor of the same user (it reserved the id for this run).

    Parameters
    ----------
    environ : Mapping[str, str], optional
        Environment (default: os.environ).

    Returns
    -------
    domain_id : int
        The id for the run.
    reservation : DomainReservation or None
        Its claim.
    """
    did = requested_domain_id(environ)
    if did is None:
        r = reserve_domain_id()
        return r.domain_id, r
    for _ in range(3):
        r = try_reserve(did)
        if r is not None:
            return did, r
        h = _holder(did)
        if h is None:
            continue          # released meanwhile: try again
        if h[0] in _self_and_ancestors() and h[1] == os.geteuid():
            return did, None
        user = "unknown" if h[1] is None else _user(h[1])
        raise DomainError(f"ROS_DOMAIN_ID {did} is in use by another satsim run (pid {h[0]}, user "
                          f"{user}); unset it or choose another")
    raise DomainError(f"ROS_DOMAIN_ID {did} is in use by another satsim run (pid unknown); unset "
                      "it or choose another")


def reserve_domain_id():
    """Reserve a free domain id in [FIRST_ID, LAST_ID]; DomainError if all are taken.

    Returns
    -------
    DomainReservation
        The claim (its domain_id).
    """
    n = LAST_ID - FIRST_ID + 1
    start = zlib.crc32(f"{os.getpid()}-{time.time_ns()}".encode()) % n
    unusable = None
    for k in range(n):
        try:
            r = try_reserve(FIRST_ID + (start + k) % n)
        except DomainError as e:     # this id's lock file is unusable for this user: skip it
            unusable = e
            continue
        if r is not None:
            return r
    if unusable is not None:
        raise unusable
    raise DomainError(f"no free ROS domain id in {FIRST_ID}..{LAST_ID} (all held by other satsim runs)")
