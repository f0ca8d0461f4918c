from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_behaviours'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='The EMOBOT bank of behaviour primitives with switching and mixing controllers.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'behaviour_node = emobot_behaviours.node:main',
            'teleop_keyboard = emobot_behaviours.teleop_keyboard_node:main',
        ],
    },
)
