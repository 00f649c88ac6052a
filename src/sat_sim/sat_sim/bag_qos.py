"""The offered QoS profiles of a bag's topics (rosbag2's `offered_qos_profiles` in metadata.yaml
and the MCAP channels): the recorder writes each topic's profile from the contract
(`sat_common.interface`, the QoS every publisher of the topic offers), and a replay publishes each
topic with the profile its bag recorded, so a latched (transient-local) topic is latched again
and a late subscriber still gets it. rosbags' own Qos types; no rclpy.

Durations are rosbag2's "infinite" (sec 9223372036, nsec 854775807, how Jazzy's recorder writes
RMW_DURATION_INFINITE): the contract sets no deadline, lifespan or lease.
"""
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from sat_common.interface import Qos as ContractQos

INFINITE = QosTime(9223372036, 854775807)


def offered_qos_profiles(q):
    """[rosbags Qos] of a contract QoS `q` (one publisher's offer: keep last `q.depth`).

    Parameters
    ----------
    q : sat_common.interface.Qos
        The topic's contract QoS.

    Returns
    -------
    list of rosbags.interfaces.Qos
        One profile, as rosbag2 writes offered_qos_profiles.
    """
    return [Qos(history=QosHistory.KEEP_LAST, depth=int(q.depth),
                reliability=QosReliability.RELIABLE if q.reliable else QosReliability.BEST_EFFORT,
                durability=QosDurability.TRANSIENT_LOCAL if q.transient_local else QosDurability.VOLATILE,
                deadline=INFINITE, lifespan=INFINITE, liveliness=QosLiveliness.AUTOMATIC,
                liveliness_lease_duration=INFINITE, avoid_ros_namespace_conventions=False)]


def recorded_qos(connection):
    """The contract-style QoS to republish a bag connection with, from its offered profiles
    (None when the bag recorded none): transient local when every publisher offered it (as
    `ros2 bag play` adapts), reliable unless one offered best effort, the deepest history.

    Parameters
    ----------
    connection : rosbags connection
        A bag connection (its `ext.offered_qos_profiles`).

    Returns
    -------
    sat_common.interface.Qos or None
        The QoS to republish with; None when the bag recorded no profile.
    """
    profiles = list(getattr(getattr(connection, "ext", None), "offered_qos_profiles", None) or ())
    if not profiles:
        return None
    return ContractQos(reliable=all(p.reliability != QosReliability.BEST_EFFORT for p in profiles),
                       transient_local=all(p.durability == QosDurability.TRANSIENT_LOCAL for p in profiles),
                       depth=max(int(p.depth) for p in profiles) or 1)
