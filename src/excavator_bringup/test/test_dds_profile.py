"""The Fast DDS profile: installed, announcing every 0.25 s, given by ros_env() and env.sh.

A profile the user set (even empty) is kept everywhere. That the rmw really loads the file named
by the variable is checked at topic level in tests/test_dds_profile_loaded.py.
"""

import os
from pathlib import Path
import subprocess
from xml.etree import ElementTree

from excavator_bringup import dds_profile, processes
import pytest

NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
REPO = Path(__file__).resolve().parents[3]


def _seconds(element) -> float:
    return int(element.find('p:sec', NS).text) + int(element.find('p:nanosec', NS).text) * 1e-9


def test_the_installed_profile_is_the_default_participant_announcing_every_quarter_second():
    path = Path(dds_profile.profile_path())
    assert path.is_file() and path.name == dds_profile.FILE_NAME
    root = ElementTree.parse(path).getroot()
    assert root.tag == '{%s}profiles' % NS['p']
    (participant,) = root.findall('p:participant', NS)
    assert participant.get('is_default_profile') == 'true'
    discovery = participant.find('p:rtps/p:builtin/p:discovery_config', NS)
    announcement = _seconds(discovery.find('p:leaseAnnouncement', NS))
    lease = _seconds(discovery.find('p:leaseDuration', NS))
    assert announcement == pytest.approx(0.25)
    assert lease == pytest.approx(20.0)  # Fast DDS's default: a dead participant still goes
    # Only discovery timing: nothing else of the participant (transports, locators) is set.
    assert [child.tag.split('}')[1] for child in discovery] == [
        'leaseDuration', 'leaseAnnouncement']
    assert [e.tag.split('}')[1] for e in participant.iter()] == [
        'participant', 'rtps', 'builtin', 'discovery_config', 'leaseDuration', 'sec',
        'nanosec', 'leaseAnnouncement', 'sec', 'nanosec']


def test_ros_env_sets_the_profile_and_keeps_a_users(monkeypatch):
    monkeypatch.delenv(dds_profile.VARIABLE, raising=False)
    env = processes.ros_env(7)
    assert env[dds_profile.VARIABLE] == dds_profile.profile_path()
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST' and env['ROS_DOMAIN_ID'] == '7'
    assert dds_profile.VARIABLE not in os.environ  # ours only for the processes we start
    for users in ('/home/user/my_profile.xml', ''):  # empty: the user asks for no file
        monkeypatch.setenv(dds_profile.VARIABLE, users)
        assert processes.ros_env()[dds_profile.VARIABLE] == users
    assert processes.ros_env(**{dds_profile.VARIABLE: '/x.xml'})[dds_profile.VARIABLE] == '/x.xml'


def _shell(script: str, **env) -> str:
    base = {k: v for k, v in os.environ.items() if k != dds_profile.VARIABLE}
    return subprocess.run(['bash', '-c', script], env={**base, **env}, capture_output=True,
                          text=True, timeout=60, check=True, cwd=REPO).stdout


def test_the_module_prints_the_shell_export_only_when_the_variable_is_unset():
    show = f'eval "$(python -m excavator_bringup.dds_profile)"; echo "[${dds_profile.VARIABLE}]"'
    assert _shell(show) == f'[{dds_profile.profile_path()}]\n'
    assert _shell(show, **{dds_profile.VARIABLE: "/it's mine.xml"}) == "[/it's mine.xml]\n"
    assert dds_profile.main(['--help']) == 2


def test_env_sh_sets_the_installed_profile_unless_one_is_set():
    show = f'. scripts/env.sh >/dev/null; echo "[${dds_profile.VARIABLE}]"'
    assert _shell(show) == f'[{dds_profile.profile_path()}]\n'
    assert _shell(show, **{dds_profile.VARIABLE: '/mine.xml'}) == '[/mine.xml]\n'
    assert _shell(show, **{dds_profile.VARIABLE: ''}) == '[]\n'
