from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_bag'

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
    description='Records EMOBOT runs to rosbag2-compatible MCAP bags, recovers them and '
                'analyses them.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder_node = emobot_bag.node:main',
            'bag_recover = emobot_bag.recover:main',
            'analyze = emobot_bag.analyze:main',
        ],
    },
)
