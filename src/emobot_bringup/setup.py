from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.xml')),
        ('share/' + package_name + '/layouts', glob('layouts/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='Starts the EMOBOT node graph as separate processes, supervises it and '
                'shows it live.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'run = emobot_bringup.run:main',
            'compose = emobot_bringup.compose_node:main',
            'foxglove_node = emobot_bringup.foxglove_node:main',
            'shell_tools = emobot_bringup.shell_tools_node:main',
        ],
    },
)
