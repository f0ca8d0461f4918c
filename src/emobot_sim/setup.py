from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['worlds/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='The six-wheel EMOBOT robot in its arena, simulated with pymunk; '
                'publishes the sensor topics and /clock.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = emobot_sim.node:main',
            'sim_bench = emobot_sim.bench:main',
        ],
    },
)
