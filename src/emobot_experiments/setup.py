from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_experiments'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    package_data={package_name: ['gridworld.txt']},
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description=('Reproductions of the EMOBOT paper experiments, baselines and benchmarks, '
                 'on the pure cores.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'experiment = emobot_experiments.experiment:main',
            'bench = emobot_experiments.bench:main',
            'bench_pingpong = emobot_experiments.pingpong_node:main',
            'bench_latency_probe = emobot_experiments.latency_probe_node:main',
        ],
    },
)
