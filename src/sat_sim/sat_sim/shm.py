"""Removal of the Fast DDS shared-memory files that dead processes leave in /dev/shm.

Fast DDS' shared-memory transport keeps, per participant, a data segment `fastrtps_<16 chars>`
and per listening port `fastrtps_port<N>`, each with lock files (`_el`, `_sl`) that its owner
holds locked while alive, and per port a semaphore `sem.fastrtps_port<N>_mutex`. A process that
exits cleanly removes what it owns; a SIGKILLed one leaves its files, and the ports of the
other participants it wrote to keep their files too (the port is reference-counted in shared
memory and the dead writer never lets go), without their lock files once their owners exited.
`fastdds shm clean` only knows the first case. `clean_dead_files` removes

- a segment or port whose lock files exist and are not locked (its owner is dead: the rule of
  `fastdds shm clean`), and
- a port without lock files in the port range of `domain_id` (the run's own domain, which the
  caller holds the reservation of, so no other satsim graph uses it),

and only if no live process has any of its files mapped or open: the files of a graph that is
still running are never touched.
"""
import fcntl
import os
import re

SHM_DIR = "/dev/shm"
_NAME = re.compile(r"^(?:sem\.)?(fastrtps_(?:port\d{1,5}|[0-9a-z]{16}))(?:_el|_sl|_mutex)?$")
_PORT = re.compile(r"^fastrtps_port(\d{1,5})$")


def domain_ports(domain_id):
    """The shared-memory port numbers of a ROS domain: the RTPS ports 7400 + 250 d + [0, 250).

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID.

    Returns
    -------
    range
        The ports.
    """
    base = 7400 + 250 * int(domain_id)
    return range(base, base + 250)


def files_in_use(shm_dir=SHM_DIR):
    """Every file under `shm_dir` that a live process (one we may inspect) has mapped or open.

    Parameters
    ----------
    shm_dir : str, optional
        The shared-memory directory.

    Returns
    -------
    set of str
        Paths.
    """
    used = set()
    prefix = shm_dir.rstrip("/") + "/"
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/maps", encoding="utf-8", errors="replace") as f:
                for line in f:
                    i = line.find(prefix)
                    if i >= 0:
                        used.add(line[i:].strip().removesuffix(" (deleted)"))
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    target = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if target.startswith(prefix):
                    used.add(target.removesuffix(" (deleted)"))
        except OSError:   # gone meanwhile, or not ours to read
            continue
    return used


def is_locked(path):
    """Does a live process hold a lock on `path` (Fast DDS' liveness lock files)?

    Parameters
    ----------
    path : str
        The file.

    Returns
    -------
    bool
        True when locked (False when it cannot be opened).
    """
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        return True
    finally:
        os.close(fd)      # closing drops the probe's own lock


def clean_dead_files(domain_id=None, shm_dir=SHM_DIR):
    """Remove the Fast DDS shared-memory files of dead processes (rules in the module
    docstring).

    Parameters
    ----------
    domain_id : int, optional
        Also the port files of this domain (default: only the dead processes' segments).
    shm_dir : str, optional
        The shared-memory directory.

    Returns
    -------
    list of str
        The sorted names removed.
    """
    try:
        names = os.listdir(shm_dir)
    except OSError:
        return []
    groups = {}
    for name in names:
        m = _NAME.match(name)
        if m:
            groups.setdefault(m.group(1), []).append(name)
    if not groups:
        return []
    ours = set(domain_ports(domain_id)) if domain_id is not None else set()
    used = files_in_use(shm_dir)
    removed = []
    for base, files in sorted(groups.items()):
        paths = [os.path.join(shm_dir, f) for f in files]
        locks = [p for p in paths if p.endswith(("_el", "_sl"))]
        if locks:
            if any(is_locked(p) for p in locks):
                continue
        else:
            port = _PORT.match(base)
            if port is None or int(port.group(1)) not in ours:
                continue
        if any(p in used for p in paths):
            continue
        for p in paths:
            try:
                os.remove(p)
                removed.append(os.path.basename(p))
            except OSError:
                pass
    return sorted(removed)
