"""Domain leases and the loopback discovery profile (no ROS needed)."""

import subprocess
import xml.etree.ElementTree as ET

from experiment_manager.ros_domain import (
    discovery_port, lease_domain, local_ros_env, LOCALHOST_PEER_RANGE, PEER_HEADROOM,
    write_peers_profile)

from helpers.trial_process import domain_leased


def test_discovery_port_is_the_rtps_well_known_unicast_metatraffic_port():
    assert discovery_port(0, 0) == 7410   # the port every ROS 2 user has seen in Wireshark
    assert discovery_port(0, 1) == 7412
    assert discovery_port(101, 3) == 7400 + 250 * 101 + 10 + 6


def test_peers_profile_lists_every_participant_port_on_loopback_only(tmp_path):
    path = write_peers_profile(tmp_path / 'p.xml', 120, participants=53)
    ns = {'f': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    root = ET.parse(path).getroot()
    participant = root.find('f:participant', ns)
    assert participant.get('is_default_profile') == 'true'
    locators = participant.findall('.//f:initialPeersList/f:locator/f:udpv4', ns)
    assert {loc.find('f:address', ns).text for loc in locators} == {'127.0.0.1'}
    ports = [int(loc.find('f:port', ns).text) for loc in locators]
    assert ports == [discovery_port(120, i) for i in range(53 + PEER_HEADROOM)]


def test_peers_profile_never_lists_fewer_than_rmw_nor_ports_beyond_65535(tmp_path):
    ns = {'f': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    few = ET.parse(write_peers_profile(tmp_path / 'a.xml', 101, participants=4)).getroot()
    assert len(few.findall('.//f:locator', ns)) == LOCALHOST_PEER_RANGE
    high = ET.parse(write_peers_profile(tmp_path / 'b.xml', 232, participants=100)).getroot()
    ports = [int(p.text) for p in high.findall('.//f:port', ns)]
    assert ports and max(ports) < 65535


def test_local_env_keeps_a_users_own_profile(tmp_path):
    with lease_domain() as lease:
        profile = tmp_path / 'p.xml'
        env = local_ros_env(lease.domain_id, {'FASTRTPS_DEFAULT_PROFILES_FILE': '/mine.xml'},
                            peers_profile=profile)
        assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == '/mine.xml'
        env = local_ros_env(lease.domain_id, {}, peers_profile=profile)
        assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(profile)
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
        assert env['ROS_DOMAIN_ID'] == str(lease.domain_id)


def test_a_process_that_inherits_the_lease_holds_it_after_the_leaser_let_go():
    lease = lease_domain()
    child = subprocess.Popen(['sleep', '30'], pass_fds=(lease.fd,))
    try:
        lease.release()
        assert domain_leased(lease.domain_id), 'released while a process of it runs'
    finally:
        child.kill()
        child.wait(10)
    assert not domain_leased(lease.domain_id)
