from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_sensors'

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
    description=('Virtual sensors (Active, Food, Home, Distraction) of the EMOBOT sensory '
                 'upstream.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'virtual_sensors_node = emobot_sensors.node:main',
        ],
    },
)
